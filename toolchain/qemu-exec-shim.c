// qemu-exec-shim: lets a program running under qemu-user re-execute a binary of its own
// architecture (test-only; built by toolchain/make-sysroot.sh into <sysroot>/usr/lib/slipnav/ and
// preloaded into test processes by the cross toolchain's CMAKE_CROSSCOMPILING_EMULATOR).
//
// Why: GoogleTest's "threadsafe" death tests re-execute the test binary (clone + execv). Under
// qemu-user the guest's execve() reaches the host kernel, which cannot run a foreign ELF unless
// binfmt_misc is set up (it is not in containers or CI) and fails with ENOEXEC. This shim wraps
// execv/execve: when the target is an ELF of the guest's own machine type, it executes
//   $SLIPNAV_QEMU -L $SLIPNAV_QEMU_LD_PREFIX -E LD_PRELOAD=<this shim> -0 argv0 path args...
// instead (LD_PRELOAD is removed from the host-side environment so the host loader does not try
// to preload a foreign library). Anything else is passed through unchanged.
#define _GNU_SOURCE
#include <elf.h>
#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/syscall.h>
#include <unistd.h>

#if defined(__aarch64__)
#define SHIM_MACHINE EM_AARCH64
#elif defined(__arm__)
#define SHIM_MACHINE EM_ARM
#elif defined(__s390x__)
#define SHIM_MACHINE EM_S390
#else
#define SHIM_MACHINE EM_NONE
#endif

#define SHIM_PATH "/usr/lib/slipnav/qemu-exec-shim.so"
#define SHIM_MAX_ARGS 256
#define SHIM_MAX_ENV 1024

extern char** environ;

static int is_guest_elf(const char* path) {
  int fd = open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return 0;
  unsigned char header[64];
  ssize_t n = read(fd, header, sizeof(header));
  close(fd);
  if (n < 20 || memcmp(header, ELFMAG, SELFMAG) != 0) return 0;
  // e_machine is at offset 18 in both ELF classes, in the file's byte order (the guest's own).
  unsigned short machine;
  memcpy(&machine, header + 18, sizeof(machine));
  return machine == SHIM_MACHINE;
}

static int raw_execve(const char* path, char* const argv[], char* const envp[]) {
  return (int)syscall(SYS_execve, path, argv, envp);
}

int execve(const char* path, char* const argv[], char* const envp[]) {
  const char* qemu = getenv("SLIPNAV_QEMU");
  const char* prefix = getenv("SLIPNAV_QEMU_LD_PREFIX");
  if (qemu == NULL || prefix == NULL || !is_guest_elf(path)) {
    return raw_execve(path, argv, envp);
  }
  char* args[SHIM_MAX_ARGS];
  int k = 0;
  args[k++] = (char*)qemu;
  args[k++] = (char*)"-L";
  args[k++] = (char*)prefix;
  args[k++] = (char*)"-E";
  args[k++] = (char*)"LD_PRELOAD=" SHIM_PATH;
  args[k++] = (char*)"-0";
  args[k++] = (argv[0] != NULL) ? argv[0] : (char*)path;
  args[k++] = (char*)path;
  for (int i = 1; argv[i] != NULL; ++i) {
    if (k >= SHIM_MAX_ARGS - 1) {
      errno = E2BIG;
      return -1;
    }
    args[k++] = argv[i];
  }
  args[k] = NULL;
  char* env[SHIM_MAX_ENV];
  int e = 0;
  for (int i = 0; envp != NULL && envp[i] != NULL; ++i) {
    if (strncmp(envp[i], "LD_PRELOAD=", 11) == 0) continue;
    if (e >= SHIM_MAX_ENV - 1) {
      errno = E2BIG;
      return -1;
    }
    env[e++] = envp[i];
  }
  env[e] = NULL;
  return raw_execve(qemu, args, env);
}

int execv(const char* path, char* const argv[]) { return execve(path, argv, environ); }
