// Atomic output files: every file the tools write goes to a temporary file in
// the same directory ("<path>.tmp-<pid>-<n>") and is renamed over `path` only
// once it is complete, so a run that fails midway (bad option found late, a
// full disk, a read-only directory, an exception while writing) never leaves
// a half-written file and never touches an earlier output at `path`; no
// temporary file is left behind either. rename(2) within one directory is
// atomic on POSIX file systems: a reader sees the old file or the new one.
#pragma once

#include <fstream>
#include <string>
#include <string_view>

namespace spot::tools {

// Writes `bytes` to `path` atomically. Throws spot::InvalidArgument naming
// the path and the reason when the file cannot be written (e.g. "out/x.json:
// cannot write (Permission denied)"); `path` is then unchanged.
void write_file_atomic(const std::string& path, std::string_view bytes);

// For writers that stream: open, write to stream(), commit(). Without
// commit() (an exception on the way) the destructor removes the temporary
// file and `path` stays as it was. commit() throws as write_file_atomic.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path, std::ios::openmode mode = std::ios::out);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  std::ofstream& stream() { return out_; }
  const std::string& temp_path() const { return temp_; }  // for writers that need a path
  void commit();

 private:
  std::string path_, temp_;
  std::ofstream out_;
  bool committed_ = false;
};

// Renames a finished temporary file `temp` over `path` (removing `temp` and
// throwing as write_file_atomic on failure). For writers that must write to
// a path themselves (libpng through a FILE*, cairo's SVG surface): write to
// temp_path_for(path), then commit_temp_file.
std::string temp_path_for(const std::string& path);
void commit_temp_file(const std::string& temp, const std::string& path);

}  // namespace spot::tools
