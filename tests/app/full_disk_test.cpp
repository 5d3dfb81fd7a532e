// Faults (#17 item 4): the disk fills up while lungtrack writes. The command stops with one line
// naming the file it could not write and exit status 3 (OutputError), and what an earlier run
// wrote there is left intact (atomic writes: the temporary is removed, the old file stays).
// The full disk is a 1 MiB tmpfs when this process may mount one (root in a container or on
// CI); otherwise a file-size limit (ulimit -f, SIGXFSZ ignored) makes writes fail the same way.
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/resource.h>

#include <csignal>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "io/geometry_json.h"
#include "io/metaimage.h"
#include "io/projection_io.h"
#include "support/test_support.h"
#include "tests/renderer/drr_test_util.h"

namespace lt {
namespace {

namespace fs = std::filesystem;

struct SmallCase {
    std::string dir, inputs;
};

SmallCase small_case(const std::string& name) {
    SmallCase c;
    ::umount2((std::string(LT_TEST_TMP) + "/" + name + "/out").c_str(), MNT_DETACH);  // an earlier run's, if it died
    c.dir = test::scratch_dir(name);
    VolumeF ct(test::centred_grid({12, 10, 8}, {4.0, 4.0, 4.0}), 0.0f);
    write_metaimage(c.dir + "/ct.mha", ct, MetaElementType::Short, false);
    CbctGeometry g = test::small_cbct(120, 100, 2.0);
    for (int p = 0; p < 4; ++p) {
        ProjectionEntry e;
        e.file = "p.exr";
        e.angle_deg = 30.0 * p;
        g.projections.push_back(e);
    }
    write_geometry_json(c.dir + "/geometry.json", g);
    c.inputs = " --ct " + c.dir + "/ct.mha --geometry " + c.dir + "/geometry.json";
    return c;
}

void expect_one_line_status3(const test::RunResult& r, const std::string& folder) {
    EXPECT_EQ(r.exit_status, 3) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_NE(r.output.find(folder), std::string::npos) << "names the file: " << r.output;
}

TEST(FullDisk, WriteFailsInOneLineWithStatus3AndTheEarlierFilesStay) {
    const SmallCase c = small_case("full_disk");
    const std::string out = c.dir + "/out";
    fs::create_directories(out);
    const bool tmpfs = ::mount("tmpfs", out.c_str(), "tmpfs", 0, "size=1m") == 0;
    std::printf("full disk simulated by %s\n", tmpfs ? "a 1 MiB tmpfs" : "ulimit -f (no permission to mount)");

    // A first run that fits: the earlier good files.
    const auto first = test::run_lungtrack("drr" + c.inputs + " --out " + out);
    ASSERT_EQ(first.exit_status, 0) << first.output;
    const ImageF before = read_image_file(out + "/drr_0000.exr");

    test::RunResult full;
    if (tmpfs) {
        // Fill what is left but a few KiB: the next EXR (48 KiB) cannot fit.
        std::ofstream filler(out + "/filler", std::ios::binary);
        const std::string block(4096, 'x');
        while (filler.write(block.data(), std::streamsize(block.size())) && filler.flush()) {}
        filler.close();
        fs::resize_file(out + "/filler", fs::file_size(out + "/filler") - 8192);
        full = test::run_lungtrack("drr" + c.inputs + " --out " + out);
    } else {
        // The limit and the ignored SIGXFSZ pass to the child; this process gets its own back.
        rlimit old{};
        ::getrlimit(RLIMIT_FSIZE, &old);
        rlimit small = old;
        small.rlim_cur = 16 * 1024;
        auto* old_handler = std::signal(SIGXFSZ, SIG_IGN);
        ::setrlimit(RLIMIT_FSIZE, &small);
        full = test::run_lungtrack("drr" + c.inputs + " --out " + out);
        ::setrlimit(RLIMIT_FSIZE, &old);
        std::signal(SIGXFSZ, old_handler);
    }
    expect_one_line_status3(full, out);
    const ImageF after = read_image_file(out + "/drr_0000.exr");
    ASSERT_EQ(after.px.size(), before.px.size());
    EXPECT_TRUE(std::equal(after.px.begin(), after.px.end(), before.px.begin())) << "the earlier DRR changed";
    for (const auto& e : fs::directory_iterator(out))
        EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << "temporary left: " << e.path();
    if (tmpfs) ::umount(out.c_str());
}

}  // namespace
}  // namespace lt
