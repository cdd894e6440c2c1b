/* hp_search_bench.c - search timings on a database file (mmap'd, in place).
 *
 *   hp_search_bench --db FILE [--queries N] [--exhaustive N] [--frames N]
 *                   [--write-queries FILE] [--seed S]
 *
 * Independent queries (random hand-like poses, seed -1), the exhaustive
 * reference on the first of them (checked equal), and a smooth sequence
 * (poses moving between random key poses over 30 frames, as a hand in
 * 33 ms steps) seeded with the previous answer. Prints key value lines:
 *     <set> median_us <v> reached <s0> .. <s4> evaluated <e> n <count>
 * where s0..s4 are the mean shares of entries reaching each bound, after a
 * line "simd <instruction set the search used>". With a part table in the
 * database, also "parts": the same sequence through hp_pose_estimate with
 * its defaults (the product's answer: the tracked search of
 * HP_CONFIG_PARTS_CANDIDATES entries, hp_parts_rank of all of them per
 * part, the blend), in the same loop.
 */
#define _POSIX_C_SOURCE 200809L
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "bench_util.h"
#include "hands64.h"

typedef struct {
    double *t;
    double reached[5], evaluated;
    int n;
} stats_t;

static void add(stats_t *s, double us, const hp_match *m, uint32_t count)
{
    int k;
    s->t[s->n++] = us;
    for (k = 0; k < 5; k++)
        s->reached[k] += (double)m->reached[k] / count;
    s->evaluated += (double)m->evaluated / count;
}

static void report(const char *name, stats_t *s, uint32_t count)
{
    double med = median(s->t, s->n);
    printf("%s median_us %.3f reached %.6f %.6f %.6f %.6f %.6f evaluated %.6f n %d entries %u\n", name,
           med, s->reached[0] / s->n, s->reached[1] / s->n, s->reached[2] / s->n,
           s->reached[3] / s->n, s->reached[4] / s->n, s->evaluated / s->n, s->n, count);
}

static void die(const char *what, int st)
{
    fprintf(stderr, "hp_search_bench: %s: %s\n", what, hp_strerror(st));
    exit(1);
}

int main(int argc, char **argv)
{
    const char *path = NULL, *qpath = NULL;
    int nq = 200, nex = 10, nframes = 300, a, i, st;
    uint32_t seed = 777;
    struct stat sb;
    void *map;
    int fd;
    hp_db db;
    stats_t s_ind, s_ex, s_seq, s_parts;
    hp_features *qs;
    h64_rng r;
    int32_t last = -1; /* video: each search seeded with the previous frame's answer */
    void *pose_ws = NULL;
    size_t pose_ws_size = hp_pose_workspace_size();
    FILE *qf = NULL;
    double t0;

    for (a = 1; a < argc; a++) {
        if (!strcmp(argv[a], "--db") && a + 1 < argc) path = argv[++a];
        else if (!strcmp(argv[a], "--queries") && a + 1 < argc) nq = atoi(argv[++a]);
        else if (!strcmp(argv[a], "--exhaustive") && a + 1 < argc) nex = atoi(argv[++a]);
        else if (!strcmp(argv[a], "--frames") && a + 1 < argc) nframes = atoi(argv[++a]);
        else if (!strcmp(argv[a], "--write-queries") && a + 1 < argc) qpath = argv[++a];
        else if (!strcmp(argv[a], "--seed") && a + 1 < argc) seed = (uint32_t)atoi(argv[++a]);
        else break;
    }
    if (!path || a < argc || nq < 1 || nex < 0 || nex > nq || nframes < 1) {
        fprintf(stderr, "usage: hp_search_bench --db FILE [--queries N] [--exhaustive N] [--frames N] "
                        "[--write-queries FILE] [--seed S]\n");
        return 2;
    }
    if ((fd = open(path, O_RDONLY)) < 0 || fstat(fd, &sb) < 0) {
        perror(path);
        return 1;
    }
    map = mmap(NULL, (size_t)sb.st_size, PROT_READ, MAP_PRIVATE, fd, 0);
    if (map == MAP_FAILED) {
        perror("mmap");
        return 1;
    }
    t0 = now_us();
    if ((st = hp_db_open(&db, map, (size_t)sb.st_size, 0)) != HP_OK)
        die(path, st);
    fprintf(stderr, "hp_search_bench: %s: %u entries, opened and verified in %.0f ms\n", path, db.count,
            (now_us() - t0) / 1e3);

    s_ind.t = (double *)calloc((size_t)nq, sizeof(double));
    s_ex.t = (double *)calloc((size_t)nex + 1, sizeof(double));
    s_seq.t = (double *)calloc((size_t)nframes, sizeof(double));
    s_parts.t = (double *)calloc((size_t)nframes, sizeof(double));
    qs = (hp_features *)calloc((size_t)nq, sizeof *qs);
    if (!s_ind.t || !s_ex.t || !s_seq.t || !s_parts.t || !qs)
        die("allocation", HP_ERR_BUFFER);
    memset(s_ind.reached, 0, sizeof s_ind.reached);
    s_ind.n = s_ex.n = s_seq.n = s_parts.n = 0;
    s_ind.evaluated = s_ex.evaluated = s_seq.evaluated = s_parts.evaluated = 0;
    memset(s_parts.reached, 0, sizeof s_parts.reached);
    memset(s_ex.reached, 0, sizeof s_ex.reached);
    memset(s_seq.reached, 0, sizeof s_seq.reached);

    r.s = seed;
    if (qpath && !(qf = fopen(qpath, "wb"))) {
        perror(qpath);
        return 1;
    }
    for (i = 0; i < nq; i++) {
        hp_bitmap64 sil;
        hp_match m, ref;
        double t;
        h64_hand(&sil, &r);
        h64_features(&sil, &qs[i]);
        t = now_us();
        st = hp_search(&db, &qs[i], -1, &m);
        t = now_us() - t;
        if (st < 0)
            die("hp_search", st);
        add(&s_ind, t, &m, db.count);
        if (qf) {
            int32_t idx = m.index;
            fwrite(qs[i].hlac, 1, HP_HLAC_SIZE, qf);
            fwrite(&idx, sizeof idx, 1, qf);
        }
        if (i < nex) {
            t = now_us();
            st = hp_search_exhaustive(&db, &qs[i], &ref);
            t = now_us() - t;
            if (st < 0)
                die("hp_search_exhaustive", st);
            if (ref.index != m.index || ref.e_q8 != m.e_q8 || ref.runner_up != m.runner_up ||
                ref.runner_up_e_q8 != m.runner_up_e_q8) {
                fprintf(stderr, "hp_search_bench: query %d: fast and exhaustive disagree\n", i);
                return 1;
            }
            add(&s_ex, t, &ref, db.count);
        }
    }
    if (qf && fclose(qf)) {
        perror(qpath);
        return 1;
    }

    if (!(pose_ws = malloc(pose_ws_size)) || hp_pose_workspace_init(pose_ws, pose_ws_size) != HP_OK) {
        fprintf(stderr, "hp_search_bench: no pose workspace\n");
        return 1;
    }
    {
        h64_pose from, to, p;
        h64_random_pose(&from, &r);
        h64_random_pose(&to, &r);
        for (i = 0; i < nframes; i++) {
            hp_bitmap64 sil;
            hp_features q;
            hp_match m;
            double t;
            if (i % 30 == 0 && i) {
                from = to;
                h64_random_pose(&to, &r);
            }
            h64_lerp(&from, &to, (i % 30) / 30.0, &p);
            h64_draw(&sil, &p);
            h64_features(&sil, &q);
            t = now_us();
            st = hp_search(&db, &q, last, &m);
            t = now_us() - t;
            if (st < 0)
                die("hp_search", st);
            if (st == HP_OK)
                last = m.index;
            add(&s_seq, t, &m, db.count);
            if (db.header.flags & HP_DB_FLAG_PARTS) {
                hp_pose pose;
                t = now_us();
                st = hp_pose_estimate(&db, NULL, &q, pose_ws, pose_ws_size, &pose);
                t = now_us() - t;
                if (st < 0)
                    die("hp_pose_estimate", st);
                add(&s_parts, t, &pose.match, db.count);
            }
        }
    }
    printf("simd %s\n", hp_search_simd());
    report("independent", &s_ind, db.count);
    if (nex)
        report("exhaustive", &s_ex, db.count);
    report("sequence", &s_seq, db.count);
    if (s_parts.n)
        report("parts", &s_parts, db.count);
    free(pose_ws);
    munmap(map, (size_t)sb.st_size);
    close(fd);
    return 0;
}
