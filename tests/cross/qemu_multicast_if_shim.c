/* LD_PRELOAD shim for Fast DDS under qemu-user (docs/deploy.md, DEPLOY-NOTES.md): qemu 7.2
 * does not implement setsockopt(IP_MULTICAST_IF) and returns ENOPROTOOPT, on which Fast DDS 2.9
 * gives up the output socket and sends nothing. The boards run multicast off (unicast
 * discovery), so the option has no effect there: report success and pass every other option
 * through. Built for aarch64 and preloaded into the emulated program only (qemu -E
 * LD_PRELOAD=...), never on a real board. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <netinet/in.h>
#include <sys/socket.h>

typedef int (*setsockopt_fn)(int, int, int, const void*, socklen_t);

int setsockopt(int fd, int level, int name, const void* value, socklen_t len) {
  static setsockopt_fn real = 0;
  if (!real) real = (setsockopt_fn)dlsym(RTLD_NEXT, "setsockopt");
  if (level == IPPROTO_IP && name == IP_MULTICAST_IF) return 0;
  return real(fd, level, name, value, len);
}
