#pragma once
// The evaluation component's one root exception: bad options (a gate <= 0, a threshold that is not finite),
// non-finite coordinates, image buffers whose size does not match their shape. One line, naming the function.
#include <stdexcept>

namespace host::eval {

class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

}  // namespace host::eval
