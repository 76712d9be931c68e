#pragma once
// Progress of a long stage: a bar with rate and ETA on a terminal, plain log lines (every 10% or 5 s)
// otherwise. Also the process-wide interrupt flag set by SIGINT/SIGTERM, checked between units of work.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <string>

namespace pipeline {

// Installs SIGINT/SIGTERM handlers that set the flag (a second signal kills the process as usual).
void install_interrupt_handler();
bool interrupted();

class Progress {
public:
    Progress(std::string name, size_t total);
    ~Progress();
    void advance(size_t n = 1);
    void finish();

private:
    void draw(bool final);
    std::string name_;
    size_t total_, done_ = 0;
    bool tty_;
    bool finished_ = false;
    std::chrono::steady_clock::time_point start_, last_;
    size_t last_decile_ = 0;
};

}  // namespace pipeline
