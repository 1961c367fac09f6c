#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <thread>

#include "apps/cli/process.h"
#include "monolss/core/interrupt_cleanup.h"

namespace monolss::apps {

void StartInterruptWatcher() {
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGHUP);
  // Blocked here, before any other thread exists, so every thread inherits the mask and the
  // signals reach only the watcher. (A signal the shell set to be ignored stays ignored.)
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  std::thread([stop_signals] {
    int signal_number = 0;
    if (sigwait(&stop_signals, &signal_number) != 0) return;
    std::fprintf(stderr, "\nmonolss: stopped by %s; outputs of this run removed, earlier ones left as they were\n",
                 strsignal(signal_number));
    RemoveTemporaryPaths();
    ::_exit(128 + signal_number);
  }).detach();
}

}  // namespace monolss::apps
