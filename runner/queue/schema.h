/* schema.h: the SQL migrations of schema/NNN_*.sql, compiled into the
 * runner by runner/CMakeLists.txt (schema_sql.c in the build tree).
 * Migration k (0-based) takes a database from user_version k to k + 1. */
#ifndef GP_RUNNER_SCHEMA_H
#define GP_RUNNER_SCHEMA_H

extern const char *const gp_schema_migrations[];
extern const int gp_schema_count;

#endif
