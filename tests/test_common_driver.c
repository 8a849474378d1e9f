/* test_common_driver.c - lesson_main end to end: a fake lesson whose builders make
 * one leaf (bvh_init), run in-process on small built-in scenes at 32x24 and one
 * repetition; its exit status and the files it leaves in --out. */
#define _XOPEN_SOURCE 700          /* nftw */
#include <dirent.h>
#include <ftw.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "common/driver.h"
#include "test_common.h"

#define ID "test_driver"            /* the fake lesson's id: it names every output file */

/* What after_scene saw: the driver calls it once per scene it ran, with the tag
 * that names the scene's rows and files. */
static int scenes_run;
static char scene_tags[4][64];
static int builders_seen;
static double sah_rel[2];           /* the last scene's SAH / best SAH, per builder */

static void note_scene(const lesson *L, const char *scene, const mesh *m, const variant_result *r, int n)
{
    (void)L; (void)m;
    if (scenes_run < 4) snprintf(scene_tags[scenes_run], sizeof scene_tags[0], "%s", scene);
    scenes_run++;
    builders_seen = n;
    for (int k = 0; k < n && k < 2; k++) sah_rel[k] = r[k].sah_rel;
}

static int one_leaf(bvh *b, const mesh *m, const void *opts, char *err, size_t errlen)
{
    (void)opts;
    return bvh_init(b, m, err, errlen);
}

/* A lesson option, so that the lesson's part of the command line is reached too. */
static int leaf_option(int argc, char **argv, int *i)
{
    long v;
    return driver_int_option(argc, argv, i, "--leaf-opt", 1, 9, &v);
}

/* Two builders, so that the pictures have two panels and the CSV two rows a scene. */
static const lesson_variant leaf_variants[] = {
    { "leaf", one_leaf, NULL, 0 },
    { "leaf_too", one_leaf, NULL, 0 },
};
static const lesson fake = { .id = ID, .title = "lesson_main end to end", .default_scene = "sphere:200",
                             .help = NULL, .parse_option = leaf_option, .variants = leaf_variants,
                             .nvariants = 2, .after_scene = note_scene };

/* Every triangle its own leaf (test_util's split_halves). */
static int halves(bvh *b, const mesh *m, const void *opts, char *err, size_t errlen)
{
    (void)opts;
    if (bvh_init(b, m, err, errlen) != 0) return -1;
    split_halves(b, m, 1);
    return 0;
}
static const lesson_variant leaf_and_halves[] = {
    { "leaf", one_leaf, NULL, 0 },
    { "halves", halves, NULL, 0 },
};
static const lesson fake_halves = { .id = ID, .title = "a leaf against a full split", .default_scene = "single",
                                    .variants = leaf_and_halves, .nvariants = 2, .after_scene = note_scene };
static const lesson *running = &fake;      /* the lesson run_args runs */

/* lesson_main with a small, quick picture and timing first, then the test's own
 * arguments (so that an option left without its value stays last). */
static int run_args(const char *const *args)
{
    static const char *const quick[] = { "--width", "32", "--height", "24", "--reps", "1", "--warmup", "0" };
    char *argv[40];
    int argc = 0;
    argv[argc++] = (char *)ID;
    for (size_t k = 0; k < sizeof quick / sizeof quick[0]; k++) argv[argc++] = (char *)quick[k];
    for (; *args; args++) {
        ck_assert_int_lt(argc, 39);
        argv[argc++] = (char *)*args;
    }
    argv[argc] = NULL;
    return lesson_main(running, argc, argv);
}
#define RUN(...) run_args((const char *const[]){ __VA_ARGS__, NULL })

/* driver_opts as the program starts, taken in the parent before any test: a test
 * starts from it even unforked (CK_FORK=no, as make valgrind runs), where an
 * earlier test's options would otherwise stay set. */
static driver_options pristine;
/* Made by the test case's unchecked fixture, in the parent: its teardown removes it
 * even after a forked test failed (check's child then leaves by _exit). */
static char base_dir[256];
static char dir[320];               /* the test's own fresh folder, under base_dir */

static int remove_entry(const char *path, const struct stat *st, int flag, struct FTW *ftw)
{
    (void)st; (void)flag; (void)ftw;
    return remove(path);
}

static void case_setup(void)
{
    pristine = driver_opts;
    const char *tmp = getenv("TMPDIR");
    snprintf(base_dir, sizeof base_dir, "%s/pbvh-driver-XXXXXX", tmp && *tmp ? tmp : "/tmp");
    if (!mkdtemp(base_dir)) { perror(base_dir); base_dir[0] = '\0'; }
}

static void case_teardown(void)
{
    if (base_dir[0] && nftw(base_dir, remove_entry, 16, FTW_DEPTH | FTW_PHYS) != 0) perror(base_dir);
    base_dir[0] = '\0';
}

static void test_setup(void)
{
    ck_assert_msg(base_dir[0] != '\0', "no temporary folder");
    driver_opts = pristine;
    scenes_run = builders_seen = 0;
    sah_rel[0] = sah_rel[1] = -1.0;
    running = &fake;
    memset(scene_tags, 0, sizeof scene_tags);
    snprintf(dir, sizeof dir, "%s/XXXXXX", base_dir);
    ck_assert_msg(mkdtemp(dir) != NULL, "mkdtemp %s", dir);
}

static const char *in_dir(const char *name)
{
    static char path[512];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    return path;
}

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

/* Entries of the test's folder whose name ends in suffix ("": all of them). */
static int count_files(const char *suffix)
{
    DIR *d = opendir(dir);
    ck_assert_msg(d != NULL, "cannot list %s", dir);
    int n = 0;
    size_t ls = strlen(suffix);
    for (struct dirent *e; (e = readdir(d)) != NULL;) {
        size_t l = strlen(e->d_name);
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
        if (l >= ls && !strcmp(e->d_name + l - ls, suffix)) n++;
    }
    closedir(d);
    return n;
}

/* Lines of the CSV that begin with prefix ("": all of them); -1 without a CSV. */
static int csv_lines(const char *prefix)
{
    FILE *f = fopen(in_dir(ID ".csv"), "r");
    if (!f) return -1;
    char line[1024];
    int n = 0;
    while (fgets(line, sizeof line, f))
        if (!strncmp(line, prefix, strlen(prefix))) n++;
    fclose(f);
    return n;
}

/* Three scenes ran, under these tags, each with its two CSV rows (a builder each). */
static void check_three_tags(const char *const tags[3])
{
    ck_assert_int_eq(scenes_run, 3);
    char prefix[80];
    for (int k = 0; k < 3; k++) {
        ck_assert_str_eq(scene_tags[k], tags[k]);
        snprintf(prefix, sizeof prefix, "%s,", tags[k]);
        ck_assert_msg(csv_lines(prefix) == 2, "%s: %d rows", tags[k], csv_lines(prefix));
    }
}

/* One scene, pictures on: the CSV (a header and a row per builder), the four
 * pictures without a scene name in theirs, and the plot's data and script. */
START_TEST(test_driver_run_writes_csv_and_pictures)
{
    ck_assert_int_eq(RUN("sphere:200", "--out", dir), 0);
    ck_assert_int_eq(scenes_run, 1);
    ck_assert_int_eq(builders_seen, 2);
    ck_assert_str_eq(scene_tags[0], "sphere_200");
    ck_assert_int_eq(csv_lines(""), 3);
    ck_assert_int_eq(csv_lines("scene,builder,tris,"), 1);
    ck_assert_int_eq(csv_lines("sphere_200,leaf,"), 1);
    ck_assert_int_eq(csv_lines("sphere_200,leaf_too,"), 1);
    static const char *const files[] = { ID "_shaded.png", ID "_heat.png", ID "_heat_tris.png", ID "_boxes.png",
                                         ID "_sah_vs_build.dat", ID "_sah_vs_build.gp" };
    for (size_t k = 0; k < sizeof files / sizeof files[0]; k++)
        ck_assert_msg(exists(in_dir(files[k])), "%s was not written", files[k]);
}
END_TEST

/* --no-images: the table on stdout and the CSV, and no other file. */
START_TEST(test_driver_no_images_writes_only_csv)
{
    ck_assert_int_eq(RUN("sphere:200", "--no-images", "--out", dir), 0);
    ck_assert_int_eq(scenes_run, 1);
    ck_assert_int_eq(csv_lines(""), 3);
    ck_assert_int_eq(count_files(".png"), 0);
    ck_assert_int_eq(count_files(".gp"), 0);
    ck_assert_int_eq(count_files(".dat"), 0);
    ck_assert_int_eq(count_files(""), 1);
    ck_assert(exists(in_dir(ID ".csv")));
}
END_TEST

/* --out "": refused before any scene runs. Run from the test's folder, so that a
 * relative path would land there. No pictures: were "" taken, the plot would go
 * to "" + "/name", the root folder (root may write there). */
START_TEST(test_driver_empty_out_refused)
{
    char cwd[1024];
    ck_assert_ptr_nonnull(getcwd(cwd, sizeof cwd));
    ck_assert_int_eq(chdir(dir), 0);
    int rc = RUN("sphere:200", "--no-images", "--out", "");
    int chdir_back = chdir(cwd);      /* before any assertion: unforked, the next test shares the cwd */
    ck_assert_int_eq(chdir_back, 0);
    ck_assert_int_eq(rc, 2);
    ck_assert_int_eq(scenes_run, 0);
    ck_assert_int_eq(count_files(""), 0);
    ck_assert(!exists("/" ID ".csv"));
}
END_TEST

/* The SAH constants out of range (driver.c: C_trav 0..1e9, C_isect 1e-9..1e9) are
 * refused before any scene runs, and leave the constants as they were. */
START_TEST(test_driver_cost_out_of_range_refused)
{
    static const char *const bad[][2] = { { "--ctrav", "1e39" }, { "--cisect", "0" }, { "--cisect", "1e39" },
                                          { "--ctrav", "-1" } };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        ck_assert_msg(RUN("sphere:200", "--no-images", "--out", dir, bad[k][0], bad[k][1]) == 2, "%s %s",
                      bad[k][0], bad[k][1]);
        sah_params now = driver_opts.sah;
        ck_assert_msg(now.c_trav == pristine.sah.c_trav && now.c_isect == pristine.sah.c_isect, "%s %s changed them",
                      bad[k][0], bad[k][1]);
    }
    ck_assert_int_eq(scenes_run, 0);
    ck_assert_int_eq(count_files(""), 0);
}
END_TEST

/* The ends of the ranges are taken, and the run goes through with them. */
START_TEST(test_driver_cost_at_the_bounds_accepted)
{
    ck_assert_int_eq(RUN("sphere:200", "--no-images", "--out", dir, "--ctrav", "0"), 0);
    ck_assert(driver_opts.sah.c_trav == 0.0f);
    ck_assert_int_eq(RUN("sphere:200", "--no-images", "--out", dir, "--cisect", "1e-9"), 0);
    ck_assert(driver_opts.sah.c_isect == 1e-9f);
    ck_assert_int_eq(scenes_run, 2);
    ck_assert_int_eq(csv_lines("sphere_200,"), 2);
}
END_TEST

/* A CSV that cannot be written fails the run: --out goes through a regular file
 * (root may write into a read-only folder, but not below a file). The file is in
 * the test's folder, not write_temp_text's: that one is removed at exit, which a
 * forked test that fails an assertion skips (check leaves it by _exit). */
START_TEST(test_driver_unwritable_csv_fails)
{
    char file[512], out[600];
    snprintf(file, sizeof file, "%s", in_dir("plain"));
    FILE *f = fopen(file, "w");
    ck_assert_ptr_nonnull(f);
    ck_assert_int_ge(fputs("not a folder\n", f), 0);
    ck_assert_int_eq(fclose(f), 0);
    snprintf(out, sizeof out, "%s/out", file);
    ck_assert_int_eq(RUN("sphere:200", "--no-images", "--out", out), 2);
    ck_assert_int_eq(scenes_run, 1);           /* the scene ran; the write failed */
    ck_assert_int_eq(count_files(""), 1);      /* the file alone */
    struct stat st;
    ck_assert_int_eq(stat(file, &st), 0);
    ck_assert(S_ISREG(st.st_mode) && st.st_size == (off_t)strlen("not a folder\n"));
}
END_TEST

/* Two scenes of one tag: the later one's rows and files get _N, N its place on the
 * command line (3 here, with another scene between); with several scenes every
 * picture carries its scene's tag. */
START_TEST(test_driver_same_tag_gets_suffix)
{
    ck_assert_int_eq(RUN("sphere:200", "single", "sphere:200", "--out", dir), 0);
    static const char *const tags[] = { "sphere_200", "single", "sphere_200_3" };
    check_three_tags(tags);
    static const char *const kinds[] = { "shaded", "heat", "heat_tris", "boxes" };
    char name[128];
    for (size_t t = 0; t < 3; t++)
        for (size_t k = 0; k < 4; k++) {
            snprintf(name, sizeof name, ID "_%s_%s.png", tags[t], kinds[k]);
            ck_assert_msg(exists(in_dir(name)), "%s was not written", name);
        }
    ck_assert(!exists(in_dir(ID "_sphere_200_2_shaded.png")));
    ck_assert(!exists(in_dir(ID "_shaded.png")));
}
END_TEST

/* The _N of a later scene is checked against the tags given so far, its own among
 * them: random:200 twice makes random_200_2, which a scene named random:200:2 then
 * has too, so that one goes on counting. */
START_TEST(test_driver_suffixed_tags_never_collide)
{
    ck_assert_int_eq(RUN("random:200", "random:200", "random:200:2", "--no-images", "--out", dir), 0);
    static const char *const tags[] = { "random_200", "random_200_2", "random_200_2_3" };
    check_three_tags(tags);
}
END_TEST

/* SAH / best when the best SAH is 0. The empty scene: both trees cost 0 and are
 * as good as each other (1). Three point triangles spanning a flat box, with
 * C_trav = 0: the full split's leaves have no area, so it costs 0, and the one
 * leaf (3 triangles over the root's area, cost 3) is infinitely worse. */
START_TEST(test_driver_sah_ratio_when_the_best_costs_nothing)
{
    ck_assert_int_eq(RUN("empty", "--no-images", "--out", dir), 0);
    ck_assert(sah_rel[0] == 1.0 && sah_rel[1] == 1.0);
    char obj[512];
    snprintf(obj, sizeof obj, "%s", in_dir("points.obj"));
    FILE *f = fopen(obj, "w");
    ck_assert_ptr_nonnull(f);
    fputs("v 0 0 0\nv 0 0 0\nv 0 0 0\nv 1 0 0\nv 1 0 0\nv 1 0 0\nv 0 1 0\nv 0 1 0\nv 0 1 0\n"
          "f 1 2 3\nf 4 5 6\nf 7 8 9\n", f);
    ck_assert_int_eq(fclose(f), 0);
    running = &fake_halves;
    ck_assert_int_eq(RUN(obj, "--ctrav", "0", "--no-images", "--out", dir), 0);
    ck_assert_int_eq(scenes_run, 2);
    ck_assert_msg(sah_rel[1] == 1.0, "halves: %g", sah_rel[1]);
    ck_assert_msg(isinf(sah_rel[0]), "leaf: %g", sah_rel[0]);
}
END_TEST

/* An unknown option, and every option that takes a value given none (the driver's
 * and the lesson's), or a bad one for the lesson's: 2, and nothing runs. */
START_TEST(test_driver_bad_options_refused)
{
    ck_assert_int_eq(RUN("sphere:200", "--out", dir, "--no-such-option"), 2);
    static const char *const with_value[] = { "--frames", "--level", "--width", "--height", "--reps", "--warmup",
                                              "--out", "--ctrav", "--cisect", "--test", "--leaf-opt" };
    for (size_t k = 0; k < sizeof with_value / sizeof with_value[0]; k++) {
        driver_opts = pristine;      /* a refused --out leaves out_dir unset */
        ck_assert_msg(RUN("sphere:200", "--out", dir, with_value[k]) == 2, "%s without a value", with_value[k]);
    }
    ck_assert_int_eq(RUN("sphere:200", "--out", dir, "--leaf-opt", "10"), 2);
    ck_assert_int_eq(scenes_run, 0);
    ck_assert_int_eq(count_files(""), 0);
    /* The lesson's option with a good value is taken. */
    ck_assert_int_eq(RUN("sphere:200", "--no-images", "--out", dir, "--leaf-opt", "3"), 0);
    ck_assert_int_eq(scenes_run, 1);
}
END_TEST

/* --window without a display: refused (status 2) before any scene runs, with no
 * file written; --frames without --window too. The display's variables are put
 * back afterwards: unforked (CK_FORK=no), the next test shares the environment. */
START_TEST(test_driver_window_without_display_refused)
{
    char *dpy = getenv("DISPLAY") ? strdup(getenv("DISPLAY")) : NULL;
    char *way = getenv("WAYLAND_DISPLAY") ? strdup(getenv("WAYLAND_DISPLAY")) : NULL;
    unsetenv("DISPLAY");
    unsetenv("WAYLAND_DISPLAY");
    int rc = RUN("sphere:200", "--window", "--out", dir);
    if (dpy) setenv("DISPLAY", dpy, 1);
    if (way) setenv("WAYLAND_DISPLAY", way, 1);
    free(dpy);
    free(way);
    ck_assert_int_eq(rc, 2);
    driver_opts = pristine;          /* the refused run left --window set */
    ck_assert_int_eq(RUN("sphere:200", "--frames", "1", "--out", dir), 2);
    ck_assert_int_eq(scenes_run, 0);
    ck_assert_int_eq(count_files(""), 0);
}
END_TEST

/* Under a display (CI runs the suites under xvfb-run): --window --frames N runs the
 * scene, shows it for N frames and returns 0. The window shows the pictures, so
 * none is written unless --offscreen asks for them too; the CSV and the plot are. */
START_TEST(test_driver_window_draws_frames)
{
    const char *dpy = getenv("DISPLAY");
    if (!dpy || !*dpy) {
        fprintf(stderr, "note: DISPLAY is not set; the driver's window test is skipped (run under xvfb-run)\n");
        return;
    }
    ck_assert_int_eq(RUN("sphere:200", "--window", "--frames", "2", "--out", dir), 0);
    ck_assert_int_eq(scenes_run, 1);
    ck_assert_int_eq(csv_lines(""), 3);
    static const char *const pictures[] = { ID "_shaded.png", ID "_heat.png", ID "_heat_tris.png", ID "_boxes.png" };
    for (size_t k = 0; k < 4; k++) ck_assert_msg(!exists(in_dir(pictures[k])), "%s was written", pictures[k]);
    ck_assert(exists(in_dir(ID "_sah_vs_build.dat")));
    driver_opts = pristine;
    ck_assert_int_eq(RUN("sphere:200", "--window", "--frames", "1", "--offscreen", "--out", dir), 0);
    ck_assert_int_eq(scenes_run, 2);
    for (size_t k = 0; k < 4; k++) ck_assert_msg(exists(in_dir(pictures[k])), "%s was not written", pictures[k]);
}
END_TEST

TCase *tcase_driver(void)
{
    TCase *tc = tcase_create("driver");
    tcase_set_timeout(tc, 30);                 /* OpenGL under the sanitizers is slower */
    tcase_add_unchecked_fixture(tc, case_setup, case_teardown);
    tcase_add_checked_fixture(tc, test_setup, NULL);
    tcase_add_test(tc, test_driver_run_writes_csv_and_pictures);
    tcase_add_test(tc, test_driver_no_images_writes_only_csv);
    tcase_add_test(tc, test_driver_empty_out_refused);
    tcase_add_test(tc, test_driver_cost_out_of_range_refused);
    tcase_add_test(tc, test_driver_cost_at_the_bounds_accepted);
    tcase_add_test(tc, test_driver_unwritable_csv_fails);
    tcase_add_test(tc, test_driver_same_tag_gets_suffix);
    tcase_add_test(tc, test_driver_suffixed_tags_never_collide);
    tcase_add_test(tc, test_driver_sah_ratio_when_the_best_costs_nothing);
    tcase_add_test(tc, test_driver_bad_options_refused);
    tcase_add_test(tc, test_driver_window_without_display_refused);
    tcase_add_test(tc, test_driver_window_draws_frames);
    return tc;
}
