#pragma once
// The shared scratch folder (tests/common/temp_dir.h) under this suite's names.
#include "common/temp_dir.h"

namespace pipeline_test {

using sio_test::slurp;
using sio_test::TempDir;

}  // namespace pipeline_test
