#pragma once
/// The few MPI calls an asmc job makes, behind a C table. They live in a
/// module of their own (libasmc_mpi.so) that asmc loads only when an MPI
/// launcher started it, so a plain run neither loads nor initialises MPI.

extern "C" {

/// Bumped whenever the table changes; asmc refuses a module of another.
#define ASMC_TRANSPORT_ABI 1

struct AsmcTransport {
  int abi;
  /// MPI_Init_thread (serialized calls). 0 on success; else a message in err.
  int (*init)(int* rank, int* size, int* local_size, char* err, int err_bytes);
  /// Starts sending `bytes` to `dest`; a handle >= 0, or -1 on failure. The
  /// buffer must stay untouched until test_send says the send is done.
  int (*isend)(const void* data, long bytes, int dest, int tag);
  /// 1 when the send is done (the handle is then free), 0 if not, -1 on failure.
  int (*test_send)(int handle);
  /// 1 when a message with `tag` from `source` (-1: any) waits, with its
  /// sender and size; 0 when none does; -1 on failure.
  int (*iprobe)(int source, int tag, int* from, long* bytes);
  /// Receives the message iprobe announced. 0 on success.
  int (*recv)(void* data, long bytes, int source, int tag);
  /// Ends every rank of the job (MPI_Abort).
  void (*abort)(int code);
  int (*finalize)(void);
  /// The MPI library's version line.
  const char* (*library_version)(void);
};

/// The module's one exported symbol.
const AsmcTransport* asmc_mpi_transport(void);
typedef const AsmcTransport* (*AsmcTransportEntry)(void);
}
