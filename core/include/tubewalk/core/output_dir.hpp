#pragma once
/// @file output_dir.hpp
/// An `--out` directory written atomically (docs/decisions.md 91): the command writes into a
/// temporary directory beside the target (`.NAME.tubewalk-tmp-PID`), seeded with a copy of the
/// target's files so that caches such as DIR/design.json are found there, and `commit()` swaps it
/// into place with one rename (renameat2 RENAME_EXCHANGE when the target exists). A lock file
/// beside the target (`.NAME.tubewalk-lock`, flock) refuses a second writer of the same directory
/// with an InputError that names it. A run that throws, or is killed, leaves the target as it was:
/// the destructor removes an uncommitted temporary directory, and the next writer removes those a
/// killed run left behind.
#include <string>

namespace tubewalk::core {

class OutputDirectory {
 public:
  /// Takes the lock and creates the temporary directory. Throws InputError (`field`, the
  /// directory, the rule) when another process writes the same directory, when the target
  /// exists and is not a directory, or when the parent cannot be written.
  explicit OutputDirectory(const std::string& target, const std::string& field = "--out");
  ~OutputDirectory();
  OutputDirectory(const OutputDirectory&) = delete;
  OutputDirectory& operator=(const OutputDirectory&) = delete;

  /// Where to write now (the temporary directory until commit(), the target after).
  [[nodiscard]] const std::string& path() const noexcept { return committed_ ? target_ : temp_; }
  /// The directory as the user named it (for messages).
  [[nodiscard]] const std::string& target() const noexcept { return target_; }
  /// Publishes the temporary directory as the target (one rename) and releases the lock.
  void commit();

 private:
  std::string target_, temp_, lock_;
  std::string field_;
  int lock_fd_ = -1;
  bool committed_ = false;
  void release() noexcept;
};

}  // namespace tubewalk::core
