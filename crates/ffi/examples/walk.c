/* Drives an RDW session with a recorded head track through the C ABI (rdw.h) and writes the
 * session log, which `rdw replay-session LOG` (or crates/ffi's replay test) checks bit for
 * bit against the native core. Also makes the hostile calls a C caller can make and checks
 * each returns its code.
 *
 *   cc -O2 -Icrates/ffi/include crates/ffi/examples/walk.c -L$TARGET/release -lrdw_ffi -lm -o walk
 *   walk TRACK.csv LOG.json [CONTROLLER [MODEL.onnx [ROOM.toml]]]
 *
 * TRACK.csv: a header line `t,x,z,yaw`, then one pose a line (s, m, m, radians, the room
 * frame). Exit 0 when every call did what it should. */
#include "rdw.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int failures = 0;

#define EXPECT(call, code)                                                                   \
    do {                                                                                     \
        int32_t rc_ = (call);                                                                \
        if (rc_ != (code)) {                                                                 \
            fprintf(stderr, "walk.c:%d: %s returned %d, expected %d (%s)\n", __LINE__, #call, \
                    rc_, (code), rdw_last_error_message());                                  \
            failures++;                                                                      \
        }                                                                                    \
    } while (0)

static char *read_all(const char *path, size_t *len) {
    FILE *f = fopen(path, "rb");
    if (!f) {
        perror(path);
        exit(2);
    }
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = malloc((size_t)n + 1);
    if (!buf || fread(buf, 1, (size_t)n, f) != (size_t)n) {
        fprintf(stderr, "%s: cannot read\n", path);
        exit(2);
    }
    buf[n] = 0;
    fclose(f);
    if (len) *len = (size_t)n;
    return buf;
}

/* The hostile calls of issue 27, each returning a code, none crashing. */
static void hostile(const char *room) {
    RdwFrame f;
    RdwSession s = 0;
    EXPECT(rdw_update(0, 0.0, 0.0f, 0.0f, 0.0f, &f), RDW_ERR_HANDLE);
    EXPECT(rdw_update(12345, 0.0, 0.0f, 0.0f, 0.0f, &f), RDW_ERR_HANDLE);
    EXPECT(rdw_session_new(NULL, "heuristic", NULL, 0, NULL, &s), RDW_ERR_NULL);
    EXPECT(rdw_session_new("[room\nshape = ", "heuristic", NULL, 0, NULL, &s), RDW_ERR_ROOM);
    EXPECT(rdw_session_new(room, "no-such-controller", NULL, 0, NULL, &s), RDW_ERR_CONTROLLER);
    const uint8_t junk[16] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16};
    EXPECT(rdw_session_new(room, NULL, junk, sizeof junk, NULL, &s), RDW_ERR_POLICY);
    EXPECT(rdw_session_new(room, "heuristic", NULL, 0, NULL, NULL), RDW_ERR_NULL);
    EXPECT(rdw_session_new(room, "heuristic", NULL, 0, NULL, &s), RDW_OK);
    EXPECT(rdw_update(s, 0.0, 0.0f, 0.0f, 0.0f, NULL), RDW_ERR_NULL);
    EXPECT(rdw_update(s, 0.0, NAN, 0.0f, 0.0f, &f), RDW_ERR_INVALID);
    EXPECT(rdw_update(s, INFINITY, 0.0f, 0.0f, 0.0f, &f), RDW_ERR_INVALID);
    EXPECT(rdw_update(s, 0.0, 0.0f, 0.0f, 1.5f, &f), RDW_OK);
    EXPECT(rdw_update(s, 1e6, 0.0f, 0.0f, 1.5f, &f), RDW_ERR_INVALID); /* a huge time jump */
    EXPECT(rdw_update(s, -1.0, 0.0f, 0.0f, 1.5f, &f), RDW_ERR_INVALID);
    EXPECT(rdw_resync(s, 1e6, 0.0f, 0.0f, 1.5f), RDW_OK); /* ... which a resync takes */
    EXPECT(rdw_update(s, 1e6 + 0.01, 0.0f, 0.01f, 1.5f, &f), RDW_OK);
    size_t needed = 0;
    EXPECT(rdw_session_log(s, 1, NULL, 0, &needed), RDW_ERR_BUFFER);
    if (needed < 10) {
        fprintf(stderr, "walk.c: the log's size is %zu\n", needed);
        failures++;
    }
    char small[4];
    EXPECT(rdw_session_log(s, 1, small, sizeof small, &needed), RDW_ERR_BUFFER);
    EXPECT(rdw_session_free(s), RDW_OK);
    EXPECT(rdw_update(s, 1e6 + 0.02, 0.0f, 0.0f, 1.5f, &f), RDW_ERR_HANDLE); /* freed */
    EXPECT(rdw_session_free(s), RDW_ERR_HANDLE);
    if (strlen(rdw_last_error_message()) == 0) {
        fprintf(stderr, "walk.c: no message after a failed call\n");
        failures++;
    }
}

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: walk TRACK.csv LOG.json [CONTROLLER [MODEL.onnx [ROOM.toml]]]\n");
        return 2;
    }
    if (rdw_abi_version() != RDW_ABI_VERSION) {
        fprintf(stderr, "walk.c: the library's ABI is %u, this header's %u\n", rdw_abi_version(),
                (unsigned)RDW_ABI_VERSION);
        return 1;
    }
    const char *controller = argc > 3 ? argv[3] : "heuristic";
    uint8_t *model = NULL;
    size_t model_len = 0;
    RdwOptions opt;
    EXPECT(rdw_options_default(&opt), RDW_OK);
    if (argc > 4 && strlen(argv[4]) > 0) {
        model = (uint8_t *)read_all(argv[4], &model_len);
        opt.policy_name = argv[4]; /* the log names the file, so a replay reads it */
    }
    char *room = argc > 5 ? read_all(argv[5], NULL) : "";
    hostile(room);

    RdwSession s = 0;
    int32_t rc = rdw_session_new(room, controller, model, model_len, &opt, &s);
    if (rc != RDW_OK) {
        fprintf(stderr, "walk.c: rdw_session_new: %d %s\n", rc, rdw_last_error_message());
        return 1;
    }
    char *track = read_all(argv[1], NULL);
    char *line = strtok(track, "\n");
    if (!line || strncmp(line, "t,x,z,yaw", 9) != 0) {
        fprintf(stderr, "%s: expected the header t,x,z,yaw\n", argv[1]);
        return 2;
    }
    long n = 0, resets = 0;
    double tr_sum = 0.0;
    RdwFrame f;
    while ((line = strtok(NULL, "\n"))) {
        char *p = line;
        /* strtod / strtof read the shortest round-trip decimals back to the same bits. */
        double t = strtod(p, &p);
        float x = strtof(p + 1, &p);
        float z = strtof(p + 1, &p);
        float yaw = strtof(p + 1, &p);
        rc = rdw_update(s, t, x, z, yaw, &f);
        if (rc != RDW_OK) {
            fprintf(stderr, "walk.c: row %ld: rdw_update: %d %s\n", n + 1, rc,
                    rdw_last_error_message());
            return 1;
        }
        if (f.reset == RDW_RESET_DUE) resets++;
        tr_sum += f.translation_gain;
        n++;
    }
    RdwCounts c;
    EXPECT(rdw_counts(s, &c), RDW_OK);
    if ((long)c.resets != resets || (long)c.log_rows != n) {
        fprintf(stderr, "walk.c: counts %llu resets, %llu rows; frames said %ld, %ld\n",
                (unsigned long long)c.resets, (unsigned long long)c.log_rows, resets, n);
        failures++;
    }
    RdwTransform w;
    EXPECT(rdw_world_transform(s, &w), RDW_OK);
    if (w.rotation != f.world.rotation || w.x != f.world.x || w.z != f.world.z) {
        fprintf(stderr, "walk.c: the transform read back differs from the last frame's\n");
        failures++;
    }
    RdwLogRow row;
    EXPECT(rdw_session_log_row(s, c.log_rows - 1, &row), RDW_OK);
    if (!row.has_frame || row.t != f.t || row.curvature_gain != f.curvature_gain ||
        row.world.x != f.world.x) {
        fprintf(stderr, "walk.c: the last log row differs from the last frame\n");
        failures++;
    }
    EXPECT(rdw_session_log_row(s, c.log_rows, &row), RDW_ERR_INVALID);
    size_t needed = 0;
    EXPECT(rdw_session_log(s, 1, NULL, 0, &needed), RDW_ERR_BUFFER);
    char *log = malloc(needed);
    EXPECT(rdw_session_log(s, 1, log, needed, &needed), RDW_OK);
    FILE *out = fopen(argv[2], "wb");
    if (!out || fwrite(log, 1, strlen(log), out) != strlen(log) || fclose(out) != 0) {
        perror(argv[2]);
        return 1;
    }
    EXPECT(rdw_session_free(s), RDW_OK);
    printf("walk.c: %ld poses, %llu resets (wall %llu, obstacle %llu, inside %llu), %.2f m "
           "physical, %.2f m virtual, mean g_T %.4f; log %s (%zu bytes)\n",
           n, (unsigned long long)c.resets, (unsigned long long)c.resets_wall,
           (unsigned long long)c.resets_obstacle, (unsigned long long)c.resets_inside,
           c.physical_m, c.virtual_m, n ? tr_sum / n : 0.0, argv[2], needed - 1);
    if (failures) {
        fprintf(stderr, "walk.c: %d failed checks\n", failures);
        return 1;
    }
    return 0;
}
