// How fast one message moves under mmca's patient wait (simulation/src/mpi.cpp): rank 1 sends
// BYTES to rank 0, both wait by MPI_Test and a pause growing from 50 us to CAP us (CAP 0: a
// blocking MPI_Wait; CAP -1: MPI_Test and sched_yield). Rank 0 prints the wall and CPU seconds.
//   mpicc -O2 -o /tmp/mpi_transfer bench/sweep/mpi_transfer.c
//   for cap in 2000 50 0; do mpirun -np 2 [--mca btl_vader_single_copy_mechanism none]
//     /tmp/mpi_transfer 268435456 $cap; done
#include <mpi.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static void wait_capped(MPI_Request* r, long cap) {
  int done = 0;
  if (cap == 0) {
    MPI_Wait(r, MPI_STATUS_IGNORE);
    return;
  }
  long pause = cap < 50 ? cap : 50;
  for (;;) {
    MPI_Test(r, &done, MPI_STATUS_IGNORE);
    if (done) return;
    if (cap < 0) {
      sched_yield();
      continue;
    }
    struct timespec ts = {0, pause * 1000};
    nanosleep(&ts, NULL);
    pause = pause * 2 > cap ? cap : pause * 2;
  }
}

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  const long n = argc > 1 ? atol(argv[1]) : 268435456L;
  const long cap = argc > 2 ? atol(argv[2]) : 2000;
  char* buf = malloc((size_t)n);
  for (long i = 0; i < n; i += 4096) buf[i] = (char)i;  // touch every page before timing
  MPI_Barrier(MPI_COMM_WORLD);
  const double t0 = MPI_Wtime();
  const clock_t c0 = clock();
  MPI_Request r;
  if (rank == 1)
    MPI_Isend(buf, (int)n, MPI_CHAR, 0, 0, MPI_COMM_WORLD, &r);
  else
    MPI_Irecv(buf, (int)n, MPI_CHAR, 1, 0, MPI_COMM_WORLD, &r);
  wait_capped(&r, cap);
  const double mine[2] = {MPI_Wtime() - t0, (double)(clock() - c0) / CLOCKS_PER_SEC};
  double all[4];
  MPI_Gather(mine, 2, MPI_DOUBLE, all, 2, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  if (rank == 0)
    printf("bytes %ld cap %ld us: wall %.3f s, cpu rank 0 %.3f s, rank 1 %.3f s\n", n, cap,
           all[0], all[1], all[3]);
  free(buf);
  MPI_Finalize();
  return 0;
}
