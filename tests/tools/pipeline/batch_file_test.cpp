#include "tools/pipeline/batch_file.h"
#include "tools/pipeline/files.h"

#include "temp_dir.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>

namespace {
using namespace pipeline;
using pipeline_test::slurp;
using pipeline_test::TempDir;

// A batch of three tiles starting at tile 10: imagery, none, imagery; random probabilities (fixed seed).
struct Sample {
    std::vector<uint32_t> index{10, 11, 12};
    std::vector<uint8_t> present{1, 0, 1};
    std::vector<uint8_t> probs;
    BatchSpec spec{10, 3};
    Sample() {
        std::mt19937 rng(42);
        probs.resize(2 * kTileProbBytes);
        for (auto& p : probs) p = static_cast<uint8_t>(rng());
    }
};

void put32(std::string& s, uint32_t v) { s.append(reinterpret_cast<const char*>(&v), 4); }

TEST(Crc32, MatchesTheStandardCheckValueAndChains) {
    const char* text = "123456789";
    EXPECT_EQ(crc32(0, text, 9), 0xCBF43926u);
    EXPECT_EQ(crc32(crc32(0, text, 4), text + 4, 5), 0xCBF43926u);
    EXPECT_EQ(crc32(0, nullptr, 0), 0u);
    // Every length 0..40 through the 8-byte and the byte loop agrees with byte-at-a-time chaining.
    std::string s(40, '\0');
    for (size_t i = 0; i < s.size(); ++i) s[i] = static_cast<char>(i * 37 + 1);
    for (size_t n = 0; n <= s.size(); ++n) {
        uint32_t chained = 0;
        for (size_t i = 0; i < n; ++i) chained = crc32(chained, s.data() + i, 1);
        EXPECT_EQ(crc32(0, s.data(), n), chained) << "n=" << n;
    }
}

TEST(BatchFile, RoundTrips) {
    TempDir tmp;
    const Sample s;
    const auto path = batch_path(tmp.path(), 5);
    EXPECT_EQ(path.filename(), "b000005.bin");
    write_batch(path, s.index, s.present, s.probs);
    EXPECT_EQ(batch_problem(path, s.spec), "");
    const auto tiles = read_batch(path, s.spec);
    ASSERT_EQ(tiles.size(), 3u);
    EXPECT_EQ(tiles[0].index, 10u);
    EXPECT_TRUE(tiles[0].present);
    EXPECT_EQ(tiles[0].probs, std::vector<uint8_t>(s.probs.begin(), s.probs.begin() + kTileProbBytes));
    EXPECT_FALSE(tiles[1].present);
    EXPECT_TRUE(tiles[1].probs.empty());
    EXPECT_EQ(tiles[2].probs, std::vector<uint8_t>(s.probs.begin() + kTileProbBytes, s.probs.end()));
    EXPECT_EQ(slurp(path).substr(0, 4), "SIL2");
}

TEST(BatchFile, ReadsVersion1FilesWithoutAChecksum) {
    TempDir tmp;
    const Sample s;
    const auto v2 = batch_path(tmp.path(), 0);
    write_batch(v2, s.index, s.present, s.probs);
    const std::string b = slurp(v2);
    // Version 1: magic "SIOL", the same body, no CRC.
    const auto v1 = tmp.write("v1.bin", "SIOL" + b.substr(4, b.size() - 8));
    EXPECT_EQ(batch_problem(v1, s.spec), "");
    const auto a = read_batch(v1, s.spec), c = read_batch(v2, s.spec);
    ASSERT_EQ(a.size(), c.size());
    for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].probs, c[i].probs);
    // Its structure is still checked: a version-1 file with a CRC appended has 4 bytes too many.
    EXPECT_NE(batch_problem(tmp.write("v1crc.bin", "SIOL" + b.substr(4)), s.spec), "");
}

TEST(BatchFile, EveryTruncationIsCaught) {
    TempDir tmp;
    const Sample s;
    const auto path = batch_path(tmp.path(), 0);
    write_batch(path, s.index, s.present, s.probs);
    const std::string b = slurp(path);
    // Every length in the headers and around every tile boundary, and a stride through the probabilities.
    std::vector<size_t> lengths;
    for (size_t n = 0; n < 64; ++n) lengths.push_back(n);
    for (size_t edge : {13 + kTileProbBytes, 18 + kTileProbBytes, 23 + 2 * kTileProbBytes, b.size()})
        for (size_t d = 0; d < 8; ++d) lengths.push_back(edge - d);
    for (size_t n = 64; n < b.size(); n += 4099) lengths.push_back(n);
    for (size_t n : lengths) {
        if (n >= b.size()) continue;
        const auto cut = tmp.write("cut.bin", b.substr(0, n));
        const std::string problem = batch_problem(cut, s.spec);
        EXPECT_NE(problem, "") << "length " << n;
        EXPECT_THROW(read_batch(cut, s.spec), InputError) << "length " << n;
    }
    EXPECT_EQ(batch_problem(tmp.write("cut.bin", ""), s.spec), "empty file");
    EXPECT_EQ(batch_problem(tmp.write("cut.bin", b.substr(0, 100)), s.spec), "truncated (100 bytes)");
}

TEST(BatchFile, EveryFlippedByteIsCaught) {
    TempDir tmp;
    // A batch without imagery is small enough to flip every byte of it.
    const std::vector<uint32_t> index{7, 8, 9, 10};
    const std::vector<uint8_t> present{0, 0, 0, 0};
    const BatchSpec spec{7, 4};
    const auto path = batch_path(tmp.path(), 0);
    write_batch(path, index, present, {});
    const std::string b = slurp(path);
    ASSERT_EQ(b.size(), 4u + 4 + 4 * 5 + 4);
    for (size_t at = 0; at < b.size(); ++at)
        for (uint8_t mask : {0x01, 0x80, 0xff}) {
            std::string bad = b;
            bad[at] = static_cast<char>(bad[at] ^ mask);
            EXPECT_NE(batch_problem(tmp.write("flip.bin", bad), spec), "") << "byte " << at << " ^ " << int(mask);
        }
    // With lane images: a flip anywhere in them fails the checksum.
    const Sample s;
    write_batch(path, s.index, s.present, s.probs);
    const std::string big = slurp(path);
    for (size_t at = 13; at < big.size(); at += 7919) {
        std::string bad = big;
        bad[at] = static_cast<char>(bad[at] ^ 0x10);
        const auto p = tmp.write("flip.bin", bad);
        EXPECT_NE(batch_problem(p, s.spec), "") << "byte " << at;
        EXPECT_THROW(read_batch(p, s.spec), InputError) << "byte " << at;
    }
    std::string bad = big;
    bad[100] = static_cast<char>(bad[100] ^ 1);
    EXPECT_EQ(batch_problem(tmp.write("flip.bin", bad), s.spec), "checksum mismatch (corrupt)");
}

TEST(BatchFile, RefusesAnotherBatchsTilesAndHostileCounts) {
    TempDir tmp;
    const Sample s;
    const auto path = batch_path(tmp.path(), 0);
    write_batch(path, s.index, s.present, s.probs);
    // A valid file under another batch's name (copied by hand, or another batch size).
    EXPECT_NE(batch_problem(path, BatchSpec{12, 3}), "");
    EXPECT_NE(batch_problem(path, BatchSpec{10, 2}), "");
    EXPECT_THROW(read_batch(path, BatchSpec{0, 3}), InputError);
    // A count of 2^32 - 1 tiles in an 8-byte file: refused before anything is allocated.
    std::string hostile = "SIL2";
    put32(hostile, 0xffffffffu);
    EXPECT_NE(batch_problem(tmp.write("hostile.bin", hostile), BatchSpec{0, 0xffffffffu}), "");
    EXPECT_EQ(batch_problem(tmp.write("other.bin", "hello, world"), s.spec), "not a lane-image batch file");
    EXPECT_EQ(batch_problem(tmp.path() / "absent.bin", s.spec), "missing");
    EXPECT_EQ(batch_problem(tmp.path(), s.spec), "not a regular file");
    // Bytes after the checksum.
    EXPECT_NE(batch_problem(tmp.write("long.bin", slurp(path) + "x"), s.spec), "");
}

TEST(BatchFile, ReadErrorsNameTheFile) {
    TempDir tmp;
    const Sample s;
    const auto path = tmp.write("b000000.bin", "SIL2");
    try {
        read_batch(path, s.spec);
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
    }
}

}  // namespace
