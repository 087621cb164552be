/* netfs.c: statfs(2) f_type -> network filesystem name.  The numbers are
 * the filesystems' superblock magics: linux/magic.h for those in the
 * kernel (NFS, SMB/CIFS, Ceph, AFS, Coda, 9p, ...), the vendors' sources
 * for the others (Lustre LL_SUPER_MAGIC, GPFS, BeeGFS, PanFS, Quobyte).
 * FUSE is listed too: f_type cannot tell sshfs or GlusterFS from a local
 * FUSE filesystem, and taking a network filesystem for a local one risks a
 * corrupt database, while the other mistake costs only the WAL. */
#define _XOPEN_SOURCE 700
#include "queue/netfs.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/vfs.h>

typedef struct netfs_kind {
  unsigned long magic;
  const char *name;
} netfs_kind;

static const netfs_kind NETFS[] = {
    {0x6969UL, "nfs"},               /* NFS_SUPER_MAGIC (v2, v3, v4) */
    {0x517BUL, "smb"},               /* SMB_SUPER_MAGIC */
    {0xFF534D42UL, "cifs"},          /* CIFS_SUPER_MAGIC */
    {0xFE534D42UL, "smb2"},          /* SMB2_SUPER_MAGIC */
    {0x0BD00BD0UL, "lustre"},        /* LL_SUPER_MAGIC */
    {0x47504653UL, "gpfs"},          /* GPFS_SUPER_MAGIC ("GPFS") */
    {0x19830326UL, "beegfs"},        /* BEEGFS_MAGIC (also FhGFS) */
    {0x00C36400UL, "ceph"},          /* CEPH_SUPER_MAGIC */
    {0x5346414FUL, "afs"},           /* AFS_SUPER_MAGIC (OpenAFS) */
    {0x6B414653UL, "afs"},           /* AFS_FS_MAGIC (kAFS) */
    {0x73757245UL, "coda"},          /* CODA_SUPER_MAGIC */
    {0x01021997UL, "9p"},            /* V9FS_MAGIC */
    {0xAAD7AAEAUL, "panfs"},         /* PANFS_SUPER_MAGIC */
    {0x013111A8UL, "ibrix"},         /* IBRIX (HPE) */
    {0x65735546UL, "fuse"},          /* FUSE_SUPER_MAGIC: sshfs, GlusterFS, s3fs... */
};

const char *gp_netfs_classify(unsigned long ftype) {
  ftype &= 0xFFFFFFFFUL; /* f_type is a signed long on some ABIs: compare 32 bits */
  for (size_t i = 0; i < sizeof NETFS / sizeof NETFS[0]; i++)
    if (NETFS[i].magic == ftype) return NETFS[i].name;
  return NULL;
}

int gp_netfs_probe(const char *path, char *name, size_t n, unsigned long *ftype) {
  struct stat sb;
  char *dir = NULL;
  int r = -1;
  *ftype = 0;
  if (n) name[0] = 0;
  if (stat(path, &sb) == 0 && S_ISDIR(sb.st_mode)) {
    dir = strdup(path);
  } else {
    const char *slash = strrchr(path, '/');
    if (!slash) dir = strdup(".");
    else if (slash == path) dir = strdup("/");
    else dir = strndup(path, (size_t)(slash - path));
  }
  if (!dir) return -1;
  const char *hook = getenv("GP_TEST_FSTYPE");
  if (hook && *hook) {
    *ftype = strtoul(hook, NULL, 0);
  } else {
    struct statfs fs;
    if (statfs(dir, &fs) != 0) {
      if (n) snprintf(name, n, "%s", dir);
      goto end;
    }
    *ftype = (unsigned long)fs.f_type & 0xFFFFFFFFUL;
  }
  const char *kind = gp_netfs_classify(*ftype);
  if (n) snprintf(name, n, "%s", kind ? kind : "");
  r = kind != NULL;
end:
  free(dir); /* from strdup/strndup, libc's */
  return r;
}
