// The MPI module (libasmc_mpi.so): cluster/mpi_transport.h over MPI_COMM_WORLD.

#include "cluster/mpi_transport.h"

#include <mpi.h>

#include <climits>
#include <cstdio>

namespace {

constexpr int kHandles = 4096;
MPI_Request g_requests[kHandles];
bool g_used[kHandles];

int Init(int* rank, int* size, int* local_size, char* err, int err_bytes) {
  int provided = 0;
  if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS) {
    std::snprintf(err, static_cast<std::size_t>(err_bytes), "MPI_Init_thread failed");
    return 1;
  }
  if (provided < MPI_THREAD_SERIALIZED) {
    std::snprintf(err, static_cast<std::size_t>(err_bytes),
                  "the MPI library gives thread level %d, below MPI_THREAD_SERIALIZED", provided);
    return 1;
  }
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  MPI_Comm_rank(MPI_COMM_WORLD, rank);
  MPI_Comm_size(MPI_COMM_WORLD, size);
  MPI_Comm node;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, *rank, MPI_INFO_NULL, &node);
  MPI_Comm_size(node, local_size);
  MPI_Comm_free(&node);
  return 0;
}

int Isend(const void* data, long bytes, int dest, int tag) {
  if (bytes < 0 || bytes > INT_MAX) return -1;
  for (int h = 0; h < kHandles; ++h) {
    if (g_used[h]) continue;
    if (MPI_Isend(data, static_cast<int>(bytes), MPI_BYTE, dest, tag, MPI_COMM_WORLD, &g_requests[h]) !=
        MPI_SUCCESS)
      return -1;
    g_used[h] = true;
    return h;
  }
  return -1;
}

int TestSend(int handle) {
  if (handle < 0 || handle >= kHandles || !g_used[handle]) return -1;
  int done = 0;
  if (MPI_Test(&g_requests[handle], &done, MPI_STATUS_IGNORE) != MPI_SUCCESS) return -1;
  if (done) g_used[handle] = false;
  return done ? 1 : 0;
}

int Iprobe(int source, int tag, int* from, long* bytes) {
  int flag = 0;
  MPI_Status status;
  if (MPI_Iprobe(source < 0 ? MPI_ANY_SOURCE : source, tag, MPI_COMM_WORLD, &flag, &status) != MPI_SUCCESS)
    return -1;
  if (!flag) return 0;
  int count = 0;
  MPI_Get_count(&status, MPI_BYTE, &count);
  *from = status.MPI_SOURCE;
  *bytes = count;
  return 1;
}

int Recv(void* data, long bytes, int source, int tag) {
  if (bytes < 0 || bytes > INT_MAX) return 1;
  return MPI_Recv(data, static_cast<int>(bytes), MPI_BYTE, source, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE) ==
                 MPI_SUCCESS
             ? 0
             : 1;
}

void Abort(int code) { MPI_Abort(MPI_COMM_WORLD, code); }

int Finalize() { return MPI_Finalize() == MPI_SUCCESS ? 0 : 1; }

const char* LibraryVersion() {
  static char text[MPI_MAX_LIBRARY_VERSION_STRING];
  int n = 0;
  MPI_Get_library_version(text, &n);
  for (int i = 0; i < n; ++i)
    if (text[i] == '\n' || text[i] == ',') {
      text[i] = '\0';
      break;
    }
  return text;
}

const AsmcTransport kTransport = {ASMC_TRANSPORT_ABI, Init, Isend, TestSend, Iprobe, Recv,
                                  Abort, Finalize, LibraryVersion};

}  // namespace

extern "C" __attribute__((visibility("default"))) const AsmcTransport* asmc_mpi_transport(void) {
  return &kTransport;
}
