/* test_jobfile.c: job files and --set: sweep expansion (count, order,
 * values, labels), one job per [job], defaults and explicit values hashing
 * alike, and every kind of bad input refused with the file, the line and
 * the reason, leaving the list unchanged. */
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "gp_test.h"
#include "jobs/jobfile.h"

static void write_file(const char *path, const char *text) {
  FILE *f = fopen(path, "w");
  fputs(text, f);
  fclose(f);
}

/* Parse text as a job file; expect failure with rc and every needle in the message. */
static void expect_error(const char *name, const char *text, gp_rc want, const char *n1,
                         const char *n2) {
  gp_joblist l;
  gp_error e;
  gp_joblist_init(&l);
  char path[128];
  snprintf(path, sizeof path, "jf_%s.ini", name);
  if (text) write_file(path, text);
  else unlink(path);
  memset(&e, 0, sizeof e);
  gp_rc rc = gp_jobfile_parse(path, &l, &e);
  if (rc != want || l.n != 0 || !strstr(e.msg, path) || (n1 && !strstr(e.msg, n1)) ||
      (n2 && !strstr(e.msg, n2)))
    fprintf(stderr, "case %s: rc %d (want %d), %zu jobs, message: %s\n", name, rc, want, l.n,
            e.msg);
  CHECK(rc == want);
  CHECK(l.n == 0);
  CHECK(strstr(e.msg, path) != NULL);
  if (n1) CHECK(strstr(e.msg, n1) != NULL);
  if (n2) CHECK(strstr(e.msg, n2) != NULL);
  gp_joblist_free(&l);
}

int main(void) {
  gp_joblist l;
  gp_error e;
  gp_joblist_init(&l);

  /* A sweep: 2 x 3 jobs, the last key varying fastest, label from the section. */
  write_file("jf_sweep.ini",
             "; two gaps, three seeds\n"
             "[sweep gapseed]\n"
             "D = 3, 4\n"
             "phi0 = 0.3\n"
             "seed = 1 2,3\n"
             "[job single]\n"
             "D = 3\n"
             "phi0 = 0.25\n"
             "I = 0.1\n");
  CHECK_OK(gp_jobfile_parse("jf_sweep.ini", &l, &e), &e);
  CHECK(l.n == 7);
  if (l.n == 7) {
    const double D[6] = {3, 3, 3, 4, 4, 4};
    const uint64_t seed[6] = {1, 2, 3, 1, 2, 3};
    for (int i = 0; i < 6; i++) {
      CHECK_NEAR(l.v[i].p.D, D[i], 0);
      CHECK(l.v[i].p.seed == seed[i]);
      CHECK_NEAR(l.v[i].p.phi0, 0.3, 0);
      CHECK(!strcmp(l.v[i].p.sweep, "gapseed"));
      CHECK_NEAR(l.v[i].p.W, 100 / D[i], 1e-12); /* resolved: W = 100 / D */
      CHECK(l.v[i].p.dt > 0 && l.v[i].p.dt < gp_params_dt_bound(&l.v[i].p));
      CHECK(strstr(l.v[i].origin, "jf_sweep.ini line 3") != NULL);
    }
    CHECK_NEAR(l.v[6].p.I, 0.1, 0);
    CHECK(!strcmp(l.v[6].p.sweep, "single"));
    CHECK(strstr(l.v[6].origin, "line 7") != NULL);
  }
  size_t before = l.n;

  /* Explicit defaults hash like implicit ones; the sweep label is not hashed. */
  {
    gp_joblist a, b;
    gp_joblist_init(&a);
    gp_joblist_init(&b);
    const char *sa[] = {"D=3", "phi0=0.3"};
    const char *sb[] = {"D=3", "phi0=0.3", "I=0.01", "mu_t=0.4", "sweep=x"};
    CHECK_OK(gp_jobfile_parse_sets(sa, 2, &a, &e), &e);
    CHECK_OK(gp_jobfile_parse_sets(sb, 5, &b, &e), &e);
    CHECK(a.n == 1 && b.n == 1);
    if (a.n == 1 && b.n == 1) {
      char ha[17], hb[17];
      gp_params_hash(&a.v[0].p, ha);
      gp_params_hash(&b.v[0].p, hb);
      CHECK(!strcmp(ha, hb));
      CHECK(!strcmp(b.v[0].p.sweep, "x"));
    }
    /* --set lists sweep too */
    const char *sc[] = {"D=3", "phi0=0.2,0.3", "seed=5"};
    gp_joblist_free(&a);
    CHECK_OK(gp_jobfile_parse_sets(sc, 3, &a, &e), &e);
    CHECK(a.n == 2);
    /* bad --set: names the argument */
    const char *sd[] = {"D=3", "phi0=2"};
    CHECK(gp_jobfile_parse_sets(sd, 2, &a, &e) == GP_ERR_INVALID);
    CHECK(strstr(e.msg, "--set #2") && strstr(e.msg, "phi0"));
    const char *se[] = {"D3"};
    CHECK(gp_jobfile_parse_sets(se, 1, &a, &e) == GP_ERR_INVALID);
    CHECK(strstr(e.msg, "NAME=VALUE") != NULL);
    CHECK(a.n == 2);
    gp_joblist_free(&a);
    gp_joblist_free(&b);
  }

  /* Bad input, each refused with its line and reason. */
  expect_error("unknown", "[job]\nD = 3\nphi0 = 0.3\nfoo = 1\n", GP_ERR_INVALID, "line 4",
               "unknown parameter 'foo'");
  expect_error("badnum", "[job]\nD = 3x\n", GP_ERR_INVALID, "line 2", "D");
  expect_error("range", "[sweep]\nphi0 = 0.3\nD = 3, -1\n", GP_ERR_INVALID, "line 3", "-1");
  expect_error("phi0range", "[job]\nD = 3\nphi0 = 0.8\n", GP_ERR_INVALID, "line 3", "phi0");
  expect_error("empty", "", GP_ERR_INVALID, "no jobs", NULL);
  expect_error("comments", "; nothing here\n# nor here\n", GP_ERR_INVALID, "no jobs", NULL);
  expect_error("missing", NULL, GP_ERR_IO, "cannot open", NULL);
  expect_error("dup", "[job]\nD = 3\nphi0 = 0.3\nD = 4\n", GP_ERR_INVALID, "line 4",
               "duplicate key D in [job] (first set at line 2)");
  expect_error("syntax", "[job]\nD = 3\nthis line has no equals sign\n", GP_ERR_INVALID,
               "line 3", "syntax");
  expect_error("nosection", "D = 3\n", GP_ERR_INVALID, "line 1", "outside a section");
  expect_error("badsection", "[jobs]\nD = 3\n", GP_ERR_INVALID, "line 2", "unknown section");
  expect_error("twice", "[job a]\nD = 3\nphi0 = 0.3\n[job b]\nD = 4\nphi0 = 0.3\n[job a]\nI = 1\n",
               GP_ERR_INVALID, "line 8", "appears twice");
  expect_error("listinjob", "[job]\nD = 3, 4\n", GP_ERR_INVALID, "line 2", "[sweep]");
  /* combination errors (the fill cannot reach phi0 at this D) name the section and job */
  expect_error("unreachable", "[sweep s]\nW = 3\nD = 1.2, 3\nphi0 = 0.69\n", GP_ERR_INVALID,
               "line 4: [sweep s] job D=1.2: phi0", "reaches at most");
  /* dt above the stability bound: the line of dt, and the bound */
  expect_error("dtbound", "[job]\nD = 3\nphi0 = 0.3\ndt = 0.01\n", GP_ERR_INVALID, "line 4",
               "stability bound");
  /* a good section before a bad one: still nothing */
  expect_error("partial", "[job a]\nD = 3\nphi0 = 0.3\n[job b]\nD = 0\n", GP_ERR_INVALID,
               "line 5", NULL);
  CHECK(l.n == before);
  gp_joblist_free(&l);
  TEST_END();
}
