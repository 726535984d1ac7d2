/* asmc_hil_client.c: a controller process for asmc's plant server
 * (docs/deploy.md, "Hardware in the loop"), built on the header that
 * `asmc export` writes. It sends one hello packet to the server, then
 * answers every state packet with the torque of asmc_controller_step,
 * until a stop packet or 2 s of silence.
 *
 *   asmc export --gains gains.json --out ctl/
 *   cc -std=c99 -O2 -Ictl examples/hil/asmc_hil_client.c -lm -o hil_client
 *   asmc plant-server --gains gains.json --port 47000 --duration 10 --out hil.json &
 *   ./hil_client 127.0.0.1 47000
 *
 * The wire format is little-endian, packed, one datagram per packet:
 *   hello  (client -> server, 8 bytes):   u32 magic 0x4c48534d "MSHL", u32 version 1
 *   state  (server -> client, 112 bytes): u32 magic 0x5453534d "MSST", u32 seq, f64 t [s],
 *          u64 sent_ns (server clock), f64 ts [s], f64 meas[5], f64 ref[6]
 *   torque (client -> server, 32 bytes):  u32 magic 0x5154534d "MSTQ", u32 seq (the state's),
 *          u64 sent_ns (echoed from the state), f64 tau[2] [N m]
 *   stop   (server -> client, 8 bytes):   u32 magic 0x5053534d "MSSP", u32 0
 * (this example assumes a little-endian host, as x86-64 and ARM Cortex are).
 */
#define _POSIX_C_SOURCE 200809L
#include <arpa/inet.h>
#include <netinet/in.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include "asmc_controller.h"

enum { kHello = 0x4c48534d, kState = 0x5453534d, kTorque = 0x5154534d, kStop = 0x5053534d };

int main(int argc, char **argv) {
  struct sockaddr_in server;
  struct timeval wait = {2, 0};
  unsigned char in[256], out[32];
  uint32_t word[2];
  asmc_controller c;
  long answered = 0;
  int fd;
  if (argc != 3) {
    fprintf(stderr, "usage: %s HOST PORT\n", argv[0]);
    return 2;
  }
  memset(&server, 0, sizeof server);
  server.sin_family = AF_INET;
  server.sin_port = htons((uint16_t)atoi(argv[2]));
  if (inet_pton(AF_INET, argv[1], &server.sin_addr) != 1) {
    fprintf(stderr, "%s: not an IPv4 address\n", argv[1]);
    return 2;
  }
  fd = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0 || setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &wait, sizeof wait) != 0) {
    perror("socket");
    return 2;
  }
  word[0] = kHello;
  word[1] = 1;
  if (sendto(fd, word, sizeof word, 0, (struct sockaddr *)&server, sizeof server) != (ssize_t)sizeof word) {
    perror("sendto");
    return 2;
  }
  asmc_controller_init(&c);
  for (;;) {
    double ts, meas[5], ref[6], tau[2];
    uint32_t magic, seq;
    const ssize_t n = recv(fd, in, sizeof in, 0);
    if (n < 0) {
      fprintf(stderr, "asmc_hil_client: no packet for 2 s; %ld states answered\n", answered);
      return 1;
    }
    if (n < 8) continue;
    memcpy(&magic, in, 4);
    if (magic == kStop) break;
    if (magic != kState || n != 112) continue;
    memcpy(&seq, in + 4, 4);
    memcpy(&ts, in + 24, 8);
    memcpy(meas, in + 32, sizeof meas);
    memcpy(ref, in + 72, sizeof ref);
    asmc_controller_step(&c, ts, meas, ref, tau);
    magic = kTorque;
    memcpy(out, &magic, 4);
    memcpy(out + 4, &seq, 4);
    memcpy(out + 8, in + 16, 8);
    memcpy(out + 16, tau, sizeof tau);
    if (sendto(fd, out, sizeof out, 0, (struct sockaddr *)&server, sizeof server) < 0) {
      perror("sendto");
      return 1;
    }
    ++answered;
  }
  close(fd);
  printf("asmc_hil_client: %ld states answered\n", answered);
  return 0;
}
