#pragma once
// What an interrupted run must not leave behind: staged temporary files and directories, and
// encoder children. SIGINT and SIGTERM kill the registered children, remove the registered files
// and directory trees (system calls only, as a handler must) and exit with
// 128 + the signal (130, 143), so a killed command leaves its outputs as they were before it.
#include <sys/types.h>

#include <string>

namespace qocsim::core {

// Installs the SIGINT/SIGTERM handlers (once, from main).
void InstallInterruptCleanup();

// Registers a temporary file or directory until Release; false when the registry is full (the file
// is then only removed by its owner).
bool RegisterTemporary(const std::string& path);
void ReleaseTemporary(const std::string& path);

// Registers a child process to kill on interrupt, until released.
void RegisterChild(pid_t pid);
void ReleaseChild(pid_t pid);

}  // namespace qocsim::core
