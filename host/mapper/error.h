#pragma once
// The mapper's one root exception: bad input (non-finite coordinates, eps_m <= 0, mismatched sizes) and
// contract violations are reported with a one-line message naming the function and what is wrong.
#include <stdexcept>

namespace host::mapper {

class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

}  // namespace host::mapper
