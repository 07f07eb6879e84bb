// The rendering results as JSON (fvg-render's summary.json): one place for libs/sim's result fields.
#include "fvg/sim/render_dataset.h"
#include "fvg/core/json.h"

namespace fvg {

Json RenderDatasetSummary::ToJson() const {
  return Json{{"views", views},
              {"rays_cast", rays_cast},
              {"rays_per_second", rays_per_second},
              {"render_ms", render_ms},
              {"total_ms", total_ms}};
}

}  // namespace fvg
