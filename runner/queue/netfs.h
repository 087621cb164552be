/* netfs.h: is a path on a network filesystem?  SQLite's WAL mode needs
 * shared memory between every process that opens the database, so all of
 * them must be on one host (sqlite.org/wal.html), and POSIX advisory locks
 * are unreliable on many NFS servers (sqlite.org/howtocorrupt.html 2.1).
 * The queue asks here where its database lives before it picks a journal
 * mode (queue.c); docs/cluster.md states the rules.  Not here: any policy,
 * only the classification. */
#ifndef GP_RUNNER_NETFS_H
#define GP_RUNNER_NETFS_H

#include <stddef.h>

/* The name of the network (or cluster, or possibly remote) filesystem
 * whose statfs f_type is ftype ("nfs", "lustre", "gpfs", "beegfs", "ceph",
 * "cifs", ...), or NULL for a local one (ext4, xfs, btrfs, tmpfs, overlay,
 * zfs, ...) and for any type this list does not know.  A pure function:
 * the unit test drives it with the magic numbers of linux/magic.h and of
 * the cluster filesystems' own headers. */
const char *gp_netfs_classify(unsigned long ftype);

/* Where path lives (path itself when it is a directory, else the directory
 * that holds it, which must exist): 1 when on a network filesystem, with
 * its name in name (n bytes) and its f_type in *ftype; 0 when local; -1
 * when statfs fails (errno set, name holds the directory).
 * Test hook: GP_TEST_FSTYPE=0x6969 (any f_type, hexadecimal or decimal)
 * pretends every path has that f_type, so the network-filesystem path of
 * the queue is exercised on a local disk (tests/runner/netfs*.sh). */
int gp_netfs_probe(const char *path, char *name, size_t n, unsigned long *ftype);

#endif
