#pragma once
// A private scratch folder under the system temp dir (built networks, generated routes),
// removed with everything in it when the owning command ends, however it ends.

#include <stdlib.h>

#include <filesystem>
#include <string>
#include <system_error>

#include "common/error.h"

namespace alvinn::tools {

class ScratchDir {
 public:
  // Creates TMPDIR/alvinn-PURPOSE-XXXXXX; throws alvinn::Error when it cannot.
  explicit ScratchDir(const std::string& purpose) {
    std::string tmpl =
        (std::filesystem::temp_directory_path() / ("alvinn-" + purpose + "-XXXXXX")).string();
    if (!mkdtemp(tmpl.data())) throw Error(tmpl, "cannot create a temporary folder");
    path_ = tmpl;
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace alvinn::tools
