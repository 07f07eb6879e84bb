#pragma once
// Shared by the importer fuzz targets: the import planned from a fuzzed input (what fvg-import
// reads and checks before it writes anything), with fvg::Error as the way bad input is rejected.
#include <filesystem>

#include "fuzz_support.h"
#include "fvg/import/import.h"
#include "plan.h"

namespace fvg::fuzz {

// Plans the import of `input` (a file or folder) in `format` with `plan` (one of the
// import_detail::Plan* functions); any exception but fvg::Error escapes.
inline void RejectImportPlan(ImportFormat format, const std::filesystem::path& input,
                             import_detail::ImportPlan (*plan)(const ImportOptions&)) {
  Reject([&] {
    ImportOptions options;
    options.format = format;
    options.input = input;
    options.out_dir = ScratchDir() / "unused";
    plan(options);
  });
}

}  // namespace fvg::fuzz
