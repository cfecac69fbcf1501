/*
 * One crowd episode through the flowmppi C API: replays the recorded social-force scenario
 * firmware/scenario.bin (format "FMSC" v1, see firmware/src/scenario.rs) with one of the
 * firmware's planner configurations and prints one line per step:
 *
 *   step=<k> u=<x bits>,<y bits> cost=<bits> seq=<FNV-1a of the planned sequence> len=<n> v=<x>,<y>
 *
 * the same fields, in the same format, as the firmware and the Rust host print
 * (firmware/expected/<config>.txt; `check.sh` compares them bit for bit).
 *
 * The planner lives in static storage, as it would on a microcontroller; nothing is
 * allocated except the buffer the scenario file is read into.
 *
 *   usage: episode [SCENARIO.bin] [mppi-mcu|mppi-paper|cfm-mcu|cfm-paper] [STEPS]
 */
#include "flowmppi.h"

#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Enough for every configuration on a 64-bit host (the paper CFM planner is ~0.7 MB). */
#define STORAGE_BYTES (1u << 20)
static _Alignas(FM_STORAGE_ALIGN) uint8_t storage[STORAGE_BYTES];

#define MAX_HUMANS 256

/* ---- the "FMSC" v1 scenario file: little-endian, no padding ---------------------------- */

typedef struct Scenario {
    const uint8_t *bytes;
    size_t len;
    size_t at; /* read position */
    uint32_t steps;
    uint32_t seed;
} Scenario;

static int read_u32(Scenario *s, uint32_t *out) {
    if (s->len - s->at < 4) return -1;
    const uint8_t *b = s->bytes + s->at;
    *out = (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24;
    s->at += 4;
    return 0;
}

static int read_f32(Scenario *s, float *out) {
    uint32_t bits;
    if (read_u32(s, &bits)) return -1;
    memcpy(out, &bits, sizeof *out);
    return 0;
}

static int scenario_open(Scenario *s, const uint8_t *bytes, size_t len) {
    uint32_t version;
    s->bytes = bytes;
    s->len = len;
    s->at = 0;
    if (len < 16 || memcmp(bytes, "FMSC", 4) != 0) return -1;
    s->at = 4;
    if (read_u32(s, &version) || version != 1) return -1;
    if (read_u32(s, &s->steps) || read_u32(s, &s->seed)) return -1;
    return 0;
}

/* The next step into *obs, its humans into humans[MAX_HUMANS]. */
static int scenario_next(Scenario *s, FmObservation *obs, FmHuman *humans) {
    uint32_t n;
    FmRobotState *r = &obs->robot;
    if (read_f32(s, &r->pos.x) || read_f32(s, &r->pos.y) || read_f32(s, &r->heading) ||
        read_f32(s, &r->vel.x) || read_f32(s, &r->vel.y) || read_f32(s, &obs->goal.x) ||
        read_f32(s, &obs->goal.y) || read_u32(s, &n) || n > MAX_HUMANS)
        return -1;
    for (uint32_t i = 0; i < n; i++) {
        FmHuman *h = &humans[i];
        if (read_f32(s, &h->pos.x) || read_f32(s, &h->pos.y) || read_f32(s, &h->vel.x) ||
            read_f32(s, &h->vel.y))
            return -1;
    }
    obs->humans = humans;
    obs->human_count = n;
    return 0;
}

/* ---- the line the firmware and the host print ------------------------------------------ */

static uint32_t bits(float x) {
    uint32_t b;
    memcpy(&b, &x, sizeof b);
    return b;
}

/* 64-bit FNV-1a over the little-endian bits of x then y of each control
 * (firmware/src/config.rs, sequence_hash). */
static uint64_t sequence_hash(const FmVec2 *seq, size_t len) {
    uint64_t h = 0xcbf29ce484222325ull;
    for (size_t k = 0; k < len; k++) {
        uint32_t w[2] = {bits(seq[k].x), bits(seq[k].y)};
        for (int j = 0; j < 2; j++)
            for (int i = 0; i < 4; i++) {
                h ^= (w[j] >> (8 * i)) & 0xff;
                h *= 0x00000100000001b3ull;
            }
    }
    return h;
}

static FmError check(FmError e, const char *what) {
    if (e != FM_ERROR_OK) fprintf(stderr, "episode: %s: %s\n", what, fm_error_message(e));
    return e;
}

int main(int argc, char **argv) {
    const char *path = argc > 1 ? argv[1] : "../../firmware/scenario.bin";
    const char *name = argc > 2 ? argv[2] : "cfm-mcu";

    /* The firmware's configurations (firmware/src/config.rs, cfm_config.rs): unicycle,
     * seed 7, reference parameters, the int8 mlp-h128 model shipped in the library. */
    FmConfig cfg = {.dynamics = FM_DYNAMICS_UNICYCLE, .mppi_samples = 0, .seed = 7};
    long steps;
    if (strcmp(name, "mppi-mcu") == 0) {
        cfg.planner = FM_PLANNER_KIND_MPPI, cfg.size = FM_SIZE_MCU, steps = 10;
    } else if (strcmp(name, "mppi-paper") == 0) {
        cfg.planner = FM_PLANNER_KIND_MPPI, cfg.size = FM_SIZE_PAPER, steps = 3;
    } else if (strcmp(name, "cfm-mcu") == 0) {
        cfg.planner = FM_PLANNER_KIND_CFM_MPPI_STAR, cfg.size = FM_SIZE_MCU, steps = 10;
    } else if (strcmp(name, "cfm-paper") == 0) {
        cfg.planner = FM_PLANNER_KIND_CFM_MPPI_STAR, cfg.size = FM_SIZE_PAPER, steps = 2;
    } else {
        fprintf(stderr, "episode: unknown configuration %s\n", name);
        return 2;
    }
    if (argc > 3) steps = strtol(argv[3], NULL, 10);

    /* Read the whole scenario file. */
    FILE *f = fopen(path, "rb");
    if (!f) {
        perror(path);
        return 1;
    }
    static uint8_t file[1u << 20];
    size_t len = fread(file, 1, sizeof file, f);
    fclose(f);
    Scenario sc;
    if (scenario_open(&sc, file, len)) {
        fprintf(stderr, "episode: %s is not an FMSC v1 scenario\n", path);
        return 1;
    }
    if (steps < 0 || (uint32_t)steps > sc.steps) {
        fprintf(stderr, "episode: %ld steps asked, %s has %" PRIu32 "\n", steps, path, sc.steps);
        return 1;
    }

    /* Build the planner in place in static storage. */
    size_t need = fm_planner_size(&cfg);
    if (need == 0 || need > sizeof storage) {
        fprintf(stderr, "episode: storage of %zu bytes needed, %zu available\n", need,
                sizeof storage);
        return 1;
    }
    FmPlanner *planner = NULL;
    if (check(fm_planner_init(storage, sizeof storage, &cfg, NULL, 0, &planner), "init")) return 1;
    printf("c config=%s planner=%s storage=%zu scenario_steps=%" PRIu32 " replayed=%ld\n", name,
           fm_planner_name(planner), need, sc.steps, steps);

    static FmHuman humans[MAX_HUMANS];
    FmVec2 seq[FM_HORIZON];
    for (long k = 0; k < steps; k++) {
        FmObservation obs;
        FmPlan plan;
        if (scenario_next(&sc, &obs, humans)) {
            fprintf(stderr, "episode: %s: step %ld is truncated\n", path, k);
            return 1;
        }
        if (check(fm_planner_plan(planner, &obs, &plan, seq, FM_HORIZON), "plan")) return 1;
        printf("step=%ld u=%08" PRIx32 ",%08" PRIx32 " cost=%08" PRIx32 " seq=%016" PRIx64
               " len=%zu v=%.9g,%.9g\n",
               k, bits(plan.control.x), bits(plan.control.y), bits(plan.cost),
               sequence_hash(seq, plan.sequence_len < FM_HORIZON ? plan.sequence_len : FM_HORIZON),
               plan.sequence_len, plan.control.x,
               plan.control.y);
    }
    return check(fm_planner_deinit(planner), "deinit") == FM_ERROR_OK ? 0 : 1;
}
