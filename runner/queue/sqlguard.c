/* sqlguard.c: the read-only authorizer of grainpress query (sqlguard.h). */
#include "queue/sqlguard.h"

#include <stdio.h>
#include <string.h>
#include <strings.h>

/* Pragmas that only report, with or without an argument. */
static const char *const REPORTING[] = {
    "table_info",   "table_xinfo",      "table_list",      "index_list",   "index_info",
    "index_xinfo",  "foreign_key_list", "foreign_key_check", "collation_list",
    "function_list", "module_list",     "pragma_list",     "database_list", "compile_options",
    "integrity_check", "quick_check",   "page_count",      "freelist_count", "data_version",
};
/* Pragmas that report their value when given none (and set it otherwise). */
static const char *const VALUES[] = {
    "user_version", "schema_version", "application_id", "page_size", "encoding",
    "journal_mode", "foreign_keys",   "synchronous",    "auto_vacuum", "cache_size",
};

static int in_list(const char *name, const char *const *list, size_t n) {
  for (size_t k = 0; k < n; k++)
    if (!strcasecmp(name, list[k])) return 1;
  return 0;
}

static const char *action_name(int code) {
  switch (code) {
  case SQLITE_ATTACH: return "ATTACH";
  case SQLITE_DETACH: return "DETACH";
  case SQLITE_INSERT: return "INSERT into";
  case SQLITE_UPDATE: return "UPDATE of";
  case SQLITE_DELETE: return "DELETE from";
  case SQLITE_TRANSACTION: return "a transaction";
  case SQLITE_SAVEPOINT: return "a savepoint";
  case SQLITE_ALTER_TABLE: return "ALTER TABLE";
  case SQLITE_ANALYZE: return "ANALYZE";
  case SQLITE_REINDEX: return "REINDEX";
  case SQLITE_CREATE_VTABLE: return "CREATE VIRTUAL TABLE";
  case SQLITE_DROP_VTABLE: return "DROP VIRTUAL TABLE";
  default: return "a schema change";
  }
}

static int authorize(void *ctx, int code, const char *a, const char *b, const char *db,
                     const char *trigger) {
  gp_sqlguard *g = ctx;
  (void)db;
  (void)trigger;
  switch (code) {
  case SQLITE_SELECT:
  case SQLITE_READ:
  case SQLITE_RECURSIVE: return SQLITE_OK;
  case SQLITE_FUNCTION:
    if (b && !strcasecmp(b, "load_extension")) {
      snprintf(g->why, sizeof g->why, "load_extension() is refused");
      return SQLITE_DENY;
    }
    return SQLITE_OK;
  case SQLITE_PRAGMA:
    if (a && (in_list(a, REPORTING, sizeof REPORTING / sizeof *REPORTING) ||
              (!b && in_list(a, VALUES, sizeof VALUES / sizeof *VALUES))))
      return SQLITE_OK;
    snprintf(g->why, sizeof g->why, "PRAGMA %s%s%s is refused (only pragmas that report)",
             a ? a : "?", b ? " = " : "", b ? b : "");
    return SQLITE_DENY;
  case SQLITE_UPDATE:
    /* A table-valued pragma (SELECT * FROM pragma_table_info('jobs')) asks
     * for UPDATE of sqlite_master's columns when its eponymous table is set
     * up; a real UPDATE of sqlite_master still fails: it is not read-only
     * (sqlite3_stmt_readonly) and schema writes are off (DEFENSIVE). */
    if (a && (!strcasecmp(a, "sqlite_master") || !strcasecmp(a, "sqlite_schema"))) return SQLITE_OK;
    /* fall through */
  case SQLITE_INSERT:
  case SQLITE_DELETE:
    snprintf(g->why, sizeof g->why, "%s %s is refused", action_name(code), a ? a : "?");
    return SQLITE_DENY;
  case SQLITE_ATTACH:
    snprintf(g->why, sizeof g->why, "ATTACH %s is refused", a ? a : "");
    return SQLITE_DENY;
  default:
    snprintf(g->why, sizeof g->why, "%s is refused", action_name(code));
    return SQLITE_DENY;
  }
}

int gp_sqlguard_install(sqlite3 *db, gp_sqlguard *g) {
  int off = 0, on = 1;
  g->why[0] = 0;
  if (sqlite3_db_config(db, SQLITE_DBCONFIG_ENABLE_LOAD_EXTENSION, 0, &off) != SQLITE_OK ||
      sqlite3_db_config(db, SQLITE_DBCONFIG_DEFENSIVE, 1, &on) != SQLITE_OK ||
      sqlite3_db_config(db, SQLITE_DBCONFIG_WRITABLE_SCHEMA, 0, &off) != SQLITE_OK)
    return -1;
  return sqlite3_set_authorizer(db, authorize, g) == SQLITE_OK ? 0 : -1;
}
