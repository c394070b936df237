// The `impostor` command line run from a test: in this process (impostor::run, what the executable's main
// calls), or through the real executable.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "cli.h"

struct Result {
    int status = -1;
    std::string output;  // stdout and stderr
};

// The words of a command line as a shell splits them ('...' and "..." quote).
inline std::vector<std::string> splitArgs(const std::string& s) {
    std::vector<std::string> out;
    std::string cur;
    bool word = false;
    char quote = 0;
    for (char c : s) {
        if (quote) {
            if (c == quote) quote = 0;
            else cur += c;
        } else if (c == '\'' || c == '"') {
            quote = c;
            word = true;
        } else if (c == ' ') {
            if (word) out.push_back(cur);
            cur.clear();
            word = false;
        } else {
            cur += c;
            word = true;
        }
    }
    if (word) out.push_back(cur);
    return out;
}

inline void flushAll() {
    std::fflush(stdout);
    std::fflush(stderr);
    std::cout.flush();
    std::cerr.flush();
}

// `impostor ARGS` run in this process (impostor::run, what the executable's main calls), standard output
// and error captured together: most CLI tests pay no process start-up (~0.5 s with OpenImageIO's libraries).
inline Result cli(const std::string& args) {
    std::vector<std::string> words = splitArgs(args);
    words.insert(words.begin(), "impostor");
    std::vector<char*> argv;
    for (std::string& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);
    flushAll();
    FILE* capture = std::tmpfile();
    const int saved_out = dup(1), saved_err = dup(2);
    dup2(fileno(capture), 1);
    dup2(fileno(capture), 2);
    Result r;
    r.status = impostor::run(int(words.size()), argv.data());
    flushAll();
    dup2(saved_out, 1);
    dup2(saved_err, 2);
    close(saved_out);
    close(saved_err);
    std::rewind(capture);
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, capture)) > 0) r.output.append(buf, n);
    std::fclose(capture);
    return r;
}

// A shell command line's exit status and its standard output and error together.
inline Result shell(const std::string& cmd) {
    Result r;
    FILE* p = popen((cmd + " 2>&1").c_str(), "r");
    if (!p) return r;
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
    const int st = pclose(p);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return r;
}

// The same through the real executable (a process of its own, with `env` before it).
inline Result impostorProcess(const std::string& args, const std::string& env = "") {
    return shell(env + (env.empty() ? "" : " ") + std::string(IMPOSTOR_EXE) + " " + args);
}

