/* sqlguard.h: keeps user SQL (grainpress query) read-only.  On top of the
 * read-only open, PRAGMA query_only and sqlite3_stmt_readonly, an authorizer
 * refuses at prepare time everything that is not reading: ATTACH/DETACH,
 * writes of any table (temp ones too), schema changes, transactions and
 * savepoints, pragmas outside a list of read-only ones (writable_schema
 * among those refused), and load_extension; extension loading and schema
 * writes are switched off on the connection as well (SQLITE_DBCONFIG_*).
 * Not here: running and printing the statement (commands.c). */
#ifndef GP_RUNNER_SQLGUARD_H
#define GP_RUNNER_SQLGUARD_H

#include <sqlite3.h>

/* Why the last statement was refused ("" when it was not). */
typedef struct gp_sqlguard {
  char why[256];
} gp_sqlguard;

/* Install the guard on db for every later prepare; g must outlive db's use.
 * Returns 0, or -1 when SQLite refused one of the settings. */
int gp_sqlguard_install(sqlite3 *db, gp_sqlguard *g);

#endif
