#include "progress.h"

#include <csignal>
#include <unistd.h>

namespace pipeline {
namespace {
std::atomic<bool> g_interrupted{false};

extern "C" void on_signal(int sig) {
    if (g_interrupted.exchange(true)) {  // the second signal: default action
        std::signal(sig, SIG_DFL);
        std::raise(sig);
    }
}

std::string hms(double s) {
    if (s < 0 || s > 1e7) return "--:--";
    const long t = static_cast<long>(s + 0.5);
    char buf[32];
    if (t >= 3600)
        std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
    else
        std::snprintf(buf, sizeof buf, "%ld:%02ld", t / 60, t % 60);
    return buf;
}
}  // namespace

void install_interrupt_handler() {
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
}
bool interrupted() { return g_interrupted.load(); }

Progress::Progress(std::string name, size_t total)
    : name_(std::move(name)),
      total_(total),
      tty_(isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

Progress::~Progress() { finish(); }

void Progress::advance(size_t n) {
    done_ += n;
    draw(false);
}

void Progress::finish() {
    if (finished_) return;
    finished_ = true;
    draw(true);
}

void Progress::draw(bool final) {
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double rate = elapsed > 0 ? done_ / elapsed : 0.0;
    const double eta = rate > 0 ? (total_ - std::min(done_, total_)) / rate : -1.0;
    if (tty_) {
        if (!final && now - last_ < std::chrono::milliseconds(100)) return;
        last_ = now;
        const int width = 30;
        const int filled = total_ ? static_cast<int>(width * std::min(done_, total_) / total_) : width;
        std::fprintf(stderr, "\r%-10s [%s%s] %zu/%zu %.1f/s ETA %s   ", name_.c_str(), std::string(filled, '#').c_str(),
                     std::string(width - filled, ' ').c_str(), done_, total_, rate, hms(eta).c_str());
        if (final) std::fprintf(stderr, "\n");
    } else {
        const size_t decile = total_ ? done_ * 10 / total_ : 10;
        if (!final && decile == last_decile_ && now - last_ < std::chrono::seconds(5)) return;
        last_decile_ = decile;
        last_ = now;
        std::fprintf(stderr, "%s: %zu/%zu (%.1f/s, %s elapsed, ETA %s)%s\n", name_.c_str(), done_, total_, rate,
                     hms(elapsed).c_str(), hms(eta).c_str(),
                     !final            ? ""
                     : done_ >= total_ ? " done"
                                       : " stopped");
    }
    std::fflush(stderr);
}

}  // namespace pipeline
