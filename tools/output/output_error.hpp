// Every failure of an output (a file that could not be written, a camera
// that cannot be used, an output this build lacks). The message names the
// file or setting and what failed.
#pragma once

#include <stdexcept>

namespace fountain::output {

struct OutputError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

}  // namespace fountain::output
