// Output files that are either the old complete file or the new complete one, never a torn mix:
// the bytes go to a temporary name in the target's folder, and only a file that was written,
// flushed and closed without an error is renamed over the target (rename is atomic within a
// file system). A run killed at any moment leaves complete files and, at worst, a temporary
// file whose name says what it is.
#pragma once

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace mpstopo {

// The machine, not the input, stopped the run: a file could not be written (full device, no
// permission), memory ran out, or the run was interrupted. `mpstopo` exits with status 3.
class EnvironmentError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class OutputFile {
 public:
  // Opens the temporary file; throws EnvironmentError naming the target if it cannot.
  explicit OutputFile(std::filesystem::path target);
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  // Removes the temporary file unless commit() renamed it.
  ~OutputFile();

  std::ostream& stream() { return out_; }
  // Flushes, closes and renames over the target. Throws EnvironmentError naming the target and
  // the system's reason (e.g. "No space left on device") if any of it failed.
  void commit();

 private:
  std::filesystem::path target_, temporary_;
  std::ofstream out_;
  bool committed_ = false;
};

// The whole of `bytes` as `target`, through an OutputFile.
void write_file(const std::filesystem::path& target, std::string_view bytes);

// The name the temporary file of `target` has while it is written.
std::filesystem::path temporary_name(const std::filesystem::path& target);

}  // namespace mpstopo
