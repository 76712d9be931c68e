#pragma once
#include <stdexcept>

namespace engine::model {

// Every failure of the model layer: a bad config, a weights file that does not match its config, bad input.
// Messages are one line and name the file and the tensor or field concerned.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

}  // namespace engine::model
