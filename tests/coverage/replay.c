/*
 * A libFuzzer harness's entry points driven without libFuzzer, for tests/coverage/run.py (a gcc --coverage
 * build): each file named on the command line is one input, in order; "-random N" adds N inputs of 0..95
 * pseudo-random bytes (a fixed 64-bit LCG: the same inputs every run), for a harness with no corpus.
 * -DREPLAY_INIT: the harness defines LLVMFuzzerInitialize (tests/fuzz/main.c), called once first.
 * Exit status 0 unless a file cannot be read (a harness's failed check aborts the program).
 */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
#ifdef REPLAY_INIT
int LLVMFuzzerInitialize(int *argc, char ***argv);
#endif

static int replay_file(const char *path)
{
    static uint8_t buf[1 << 20];
    size_t n;
    FILE *f = fopen(path, "rb");
    if (f == NULL) {
        fprintf(stderr, "replay: cannot open %s\n", path);
        return 1;
    }
    n = fread(buf, 1, sizeof buf, f);
    fclose(f);
    LLVMFuzzerTestOneInput(buf, n);
    return 0;
}

static void replay_random(long count)
{
    uint64_t s = 0x9e3779b97f4a7c15u;
    uint8_t buf[96];
    long i;
    for (i = 0; i < count; i++) {
        size_t k, n;
        s = s * 6364136223846793005u + 1442695040888963407u;
        n = (size_t)(s >> 33) % sizeof buf;
        for (k = 0; k < n; k++) {
            s = s * 6364136223846793005u + 1442695040888963407u;
            buf[k] = (uint8_t)(s >> 56);
        }
        LLVMFuzzerTestOneInput(buf, n);
    }
}

int main(int argc, char **argv)
{
    int i, bad = 0;
#ifdef REPLAY_INIT
    LLVMFuzzerInitialize(&argc, &argv);
#endif
    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "-random") == 0 && i + 1 < argc) {
            replay_random(strtol(argv[++i], NULL, 10));
        } else {
            bad |= replay_file(argv[i]);
        }
    }
    return bad;
}
