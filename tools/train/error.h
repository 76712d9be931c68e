#pragma once
#include <stdexcept>

namespace sio_train {

// Failures of the trainer (bad data, a checkpoint that does not match, bad options): one-line messages
// naming the file or option.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

}  // namespace sio_train
