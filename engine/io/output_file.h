// Output files that are either the old complete file or the new complete one, never a torn mix:
// the bytes go to a temporary name in the target's folder, and only a file that was written and
// closed without an error is renamed over the target (rename is atomic within a file system).
// A run killed at any moment leaves complete files and, at worst, a hidden temporary file whose
// name says what it is. Every failed write is an error that names the file and the system's
// reason ("No space left on device"): the stream writes with POSIX write() and keeps its errno.
#pragma once

#include <filesystem>
#include <ostream>
#include <stdexcept>
#include <streambuf>
#include <string>
#include <string_view>
#include <vector>

#include "engine/model/errors.h"

namespace mpstopo {

class OutputFile {
 public:
  // Opens the temporary file; throws EnvironmentError naming the target if it cannot.
  explicit OutputFile(std::filesystem::path target);
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  // Removes the temporary file unless commit() renamed it.
  ~OutputFile();

  std::ostream& stream() { return stream_; }
  // Writes what is buffered, closes and renames over the target. Throws EnvironmentError naming
  // the target and the system's reason if a write, the close or the rename failed.
  void commit();

 private:
  // A buffer in front of a file descriptor that remembers the first error of write().
  class Sink : public std::streambuf {
   public:
    Sink();
    int fd = -1;
    int error = 0;  // errno of the first failed write, 0 if none
    bool drain();   // writes the buffer out; false once a write has failed

   protected:
    int_type overflow(int_type c) override;
    int sync() override { return drain() ? 0 : -1; }

   private:
    std::vector<char> buffer_;
  };

  [[noreturn]] void fail(const std::string& what, int error) const;

  std::filesystem::path target_, temporary_;
  Sink sink_;
  std::ostream stream_;
  bool committed_ = false;
};

// The whole of `bytes` as `target`, through an OutputFile.
void write_file(const std::filesystem::path& target, std::string_view bytes);

// The name the temporary file of `target` has while it is written.
std::filesystem::path temporary_name(const std::filesystem::path& target);

}  // namespace mpstopo
