// The folder a run writes into. A run that starts in a folder used before first removes that
// run's files (the names mpstopo writes, nothing else), so that no file of an older run, say a
// summary.json that says "valid": true, sits beside the new run's; a resumed run keeps them.
// It is created only once the scene has been read and checked.
#pragma once

#include <filesystem>

namespace mpstopo {

// Creates `dir` if missing and, unless `resume`, removes the files an earlier run of mpstopo left
// there (and any temporary file of an interrupted write). Throws EnvironmentError naming the
// folder or file it cannot create or remove.
void prepare_output_folder(const std::filesystem::path& dir, bool resume);

}  // namespace mpstopo
