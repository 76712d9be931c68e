// Fuzz harness: a run folder's lanes/bNNNNNN.bin as a resume checks it (batch_problem) and reads it (read_batch),
// against the batch it must be (tiles 0, 1). The two must agree: a file batch_problem passes must read.
// Fine: pipeline::InputError from read_batch.
#include "fuzz_common.h"

#include "tools/pipeline/batch_file.h"
#include "tools/pipeline/files.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = sio_fuzz::write_input(data, size, "b000000.bin");
    const pipeline::BatchSpec spec{0, 2};
    std::string problem;
    sio_fuzz::expect_only<pipeline::InputError>([&] { problem = pipeline::batch_problem(path, spec); });
    bool read = false;
    sio_fuzz::expect_only<pipeline::InputError>([&] {
        const auto tiles = pipeline::read_batch(path, spec);
        read = true;
        for (const auto& t : tiles)
            if (t.present && t.probs.size() != pipeline::kTileProbBytes)
                sio_fuzz::bug("read_batch", "lane image of the wrong size");
    });
    if (read != problem.empty()) sio_fuzz::bug("batch_problem and read_batch disagree", problem.c_str());
    return 0;
}
