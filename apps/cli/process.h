// What the `monolss` program does as a process, beside parsing and running a command: its
// allocator policy (main.cc's mallopt settings), signal handling and handing `monolss train`
// over to `monolss-train`. Library code does none of this.
#pragma once

namespace monolss::apps {

// Gives the memory freed while a detector loaded its checkpoint back to the system: main()
// keeps freed memory for reuse (fresh pages are slow here), which would otherwise carry the
// checkpoint's ~90 MB, scattered under the network's weights, through the whole run.
void ReleaseLoadingMemory();

// SIGINT, SIGTERM and SIGHUP end the process after removing the run's temporary outputs
// (staging directories, files not yet in place), so that a stopped run leaves earlier results
// exactly as they were and nothing half-written. Call first in main(), before any thread starts.
void StartInterruptWatcher();

// `monolss train ARGS` replaces this process with `monolss-train ARGS` (found beside this
// executable); returns only by throwing monolss::Error when that program is missing.
int RunTrainProgram(int argc, char** argv);

}  // namespace monolss::apps
