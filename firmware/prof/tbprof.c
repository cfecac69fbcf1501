/* QEMU TCG plugin (API v1): executed instructions per translation block, dumped at exit. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
typedef uint64_t qemu_plugin_id_t;
struct qemu_plugin_tb;
typedef struct qemu_info_t qemu_info_t;
enum qemu_plugin_op { QEMU_PLUGIN_INLINE_ADD_U64 };
typedef void (*tb_trans_cb)(qemu_plugin_id_t, struct qemu_plugin_tb *);
typedef void (*atexit_cb)(qemu_plugin_id_t, void *);
extern void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t, tb_trans_cb);
extern uint64_t qemu_plugin_tb_vaddr(const struct qemu_plugin_tb *);
extern size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb *);
extern void qemu_plugin_register_vcpu_tb_exec_inline(struct qemu_plugin_tb *, enum qemu_plugin_op, void *, uint64_t);
extern void qemu_plugin_register_atexit_cb(qemu_plugin_id_t, atexit_cb, void *);
__attribute__((visibility("default"))) int qemu_plugin_version = 1;
struct rec { uint64_t pc, n, count; };
static struct rec *recs; static size_t nrec, cap;
static void trans(qemu_plugin_id_t id, struct qemu_plugin_tb *tb) {
  if (nrec == cap) { cap = cap ? 2 * cap : 65536; recs = realloc(recs, cap * sizeof *recs); }
  /* realloc moves records: store counters in separately allocated cells instead */
  uint64_t *c = calloc(1, sizeof *c);
  recs[nrec].pc = qemu_plugin_tb_vaddr(tb); recs[nrec].n = qemu_plugin_tb_n_insns(tb); recs[nrec].count = (uint64_t)(uintptr_t)c; nrec++;
  qemu_plugin_register_vcpu_tb_exec_inline(tb, QEMU_PLUGIN_INLINE_ADD_U64, c, 1);
}
static void done(qemu_plugin_id_t id, void *p) {
  FILE *f = fopen(getenv("TBPROF_OUT") ? getenv("TBPROF_OUT") : "tbprof.txt", "w");
  for (size_t i = 0; i < nrec; i++) fprintf(f, "%llx %llu %llu\n", (unsigned long long)recs[i].pc, (unsigned long long)recs[i].n, (unsigned long long)*(uint64_t *)(uintptr_t)recs[i].count);
  fclose(f);
}
__attribute__((visibility("default"))) int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info, int argc, char **argv) {
  qemu_plugin_register_vcpu_tb_trans_cb(id, trans);
  qemu_plugin_register_atexit_cb(id, done, NULL);
  return 0;
}
