/* test_netfs.c: the network-filesystem classifier (netfs.h) on the magic
 * numbers of the filesystems a cluster has (linux/magic.h and the vendors'
 * headers), local ones left alone, and the probe: a real statfs here, the
 * GP_TEST_FSTYPE hook, a missing directory. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "gp_test.h"
#include "queue/netfs.h"

static int is(unsigned long ftype, const char *want) {
  const char *got = gp_netfs_classify(ftype);
  if (!want) return got == NULL;
  return got && !strcmp(got, want);
}

int main(void) {
  /* network and cluster filesystems */
  CHECK(is(0x6969, "nfs"));
  CHECK(is(0x0BD00BD0, "lustre"));
  CHECK(is(0x47504653, "gpfs"));
  CHECK(is(0x19830326, "beegfs"));
  CHECK(is(0x00C36400, "ceph"));
  CHECK(is(0xFF534D42, "cifs"));
  CHECK(is(0xFE534D42, "smb2"));
  CHECK(is(0x517B, "smb"));
  CHECK(is(0x5346414F, "afs"));
  CHECK(is(0x6B414653, "afs"));
  CHECK(is(0x01021997, "9p"));
  CHECK(is(0x65735546, "fuse"));
  /* f_type as a sign-extended long (32-bit magics with the top bit set) */
  CHECK(is((unsigned long)(long)(int)0xFF534D42, "cifs"));
  /* local filesystems */
  CHECK(is(0xEF53, NULL));       /* ext2/3/4 */
  CHECK(is(0x58465342, NULL));   /* xfs */
  CHECK(is(0x9123683E, NULL));   /* btrfs */
  CHECK(is(0x01021994, NULL));   /* tmpfs */
  CHECK(is(0x794C7630, NULL));   /* overlayfs */
  CHECK(is(0x2FC12FC1, NULL));   /* zfs */
  CHECK(is(0, NULL));

  char name[32];
  unsigned long ft = 1;
  unsetenv("GP_TEST_FSTYPE");
  /* the build tree is on a local disk wherever the tests run */
  CHECK(gp_netfs_probe(".", name, sizeof name, &ft) == 0);
  CHECK(name[0] == 0);
  CHECK(gp_netfs_probe("no-such-file.db", name, sizeof name, &ft) == 0); /* its folder: . */
  CHECK(gp_netfs_probe("no/such/dir/x.db", name, sizeof name, &ft) == -1);
  CHECK(!strcmp(name, "no/such/dir"));
  /* the hook: pretend NFS (hexadecimal) or Lustre (decimal), or a local type */
  setenv("GP_TEST_FSTYPE", "0x6969", 1);
  CHECK(gp_netfs_probe("x.db", name, sizeof name, &ft) == 1);
  CHECK(!strcmp(name, "nfs") && ft == 0x6969);
  setenv("GP_TEST_FSTYPE", "198183888", 1); /* 0x0BD00BD0 */
  CHECK(gp_netfs_probe("/", name, sizeof name, &ft) == 1);
  CHECK(!strcmp(name, "lustre"));
  setenv("GP_TEST_FSTYPE", "0xEF53", 1);
  CHECK(gp_netfs_probe("x.db", name, sizeof name, &ft) == 0);
  unsetenv("GP_TEST_FSTYPE");
  TEST_END();
}
