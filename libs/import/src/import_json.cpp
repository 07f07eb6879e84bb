// The import results as JSON (fvg-import's summary.json): one place for libs/import's result fields.
#include "fvg/import/import.h"
#include "fvg/core/json.h"

namespace fvg {

Json ImportSummary::ToJson() const {
  return {{"format", format},
          {"input", input.string()},
          {"dataset", dataset_json.string()},
          {"views", views},
          {"views_with_mask", views_with_mask},
          {"masks_touching_border", masks_touching_border},
          {"images_copied", images_copied},
          {"images_converted", images_converted},
          {"plan_ms", plan_ms},
          {"write_ms", write_ms},
          {"time_ms", time_ms}};
}

}  // namespace fvg
