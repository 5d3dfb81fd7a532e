// Resource limits (#17 item 4): the memory budget follows the machine (half of physical RAM),
// LT_MEMORY_BUDGET_GB or `--memory-budget-gb` override it, and readers refuse what would exceed
// it before allocating, with the usual one-line InputError.
#include <gtest/gtest.h>
#include <unistd.h>

#include <stdlib.h>

#include "core/errors.h"
#include "core/memory_budget.h"
#include "io/metaimage.h"
#include "io/projection_io.h"
#include "io/geometry_json.h"
#include "support/test_support.h"
#include "tests/renderer/drr_test_util.h"

namespace lt {
namespace {

// Sets or clears LT_MEMORY_BUDGET_GB for one scope.
struct BudgetEnv {
    explicit BudgetEnv(const char* gb) { ::setenv(kMemoryBudgetEnv, gb, 1); }
    ~BudgetEnv() { ::unsetenv(kMemoryBudgetEnv); }
};

TEST(MemoryBudget, DefaultIsHalfOfPhysicalMemory) {
    ::unsetenv(kMemoryBudgetEnv);
    const std::size_t phys = std::size_t(::sysconf(_SC_PHYS_PAGES)) * std::size_t(::sysconf(_SC_PAGE_SIZE));
    EXPECT_EQ(memory_budget_bytes(), machine_memory_budget_bytes());
    EXPECT_NEAR(double(machine_memory_budget_bytes()), double(phys) / 2.0, double(::sysconf(_SC_PAGE_SIZE)));
}

TEST(MemoryBudget, ParsesGibAndRefusesNonsense) {
    EXPECT_EQ(parse_memory_budget_gb("0.5", "x"), std::size_t(512) << 20);
    EXPECT_EQ(parse_memory_budget_gb("16", "x"), std::size_t(16) << 30);
    for (const char* bad : {"", "0", "-1", "abc", "1e400", "nan", "inf", "2GB", "1048577"})
        EXPECT_THROW(parse_memory_budget_gb(bad, "x"), UsageError) << bad;
    BudgetEnv env("lots");
    EXPECT_THROW(memory_budget_bytes(), UsageError);
}

TEST(MemoryBudget, ReadersRefuseWhatExceedsItBeforeAllocating) {
    const std::string dir = test::scratch_dir("memory_budget");
    // 64 x 64 x 64 floats: 1 MiB of voxels; a stack of 64 images of 64 x 64.
    const VolumeF vol(test::centred_grid({64, 64, 64}, glm::dvec3(1.0)), 1.0f);
    write_metaimage(dir + "/v.mha", vol, MetaElementType::Float, true);
    {
        BudgetEnv env("0.0005");  // 512 KiB
        try {
            read_metaimage(dir + "/v.mha");
            ADD_FAILURE() << "read a 1 MiB volume under a 512 KiB budget";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("memory"), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find("v.mha"), std::string::npos) << e.what();
        }
        // One slice of the stack (16 KiB) is within it: projections stream one at a time.
        const ImageF slice = read_image_file(dir + "/v.mha", 5);
        EXPECT_EQ(slice.width, 64);
        EXPECT_EQ(slice.height, 64);
    }
    EXPECT_EQ(read_metaimage(dir + "/v.mha").data.size(), std::size_t(64 * 64 * 64));
}

TEST(MemoryBudget, CommandLineOptionReachesTheReaders) {
    const std::string dir = test::scratch_dir("memory_budget_cli");
    const VolumeF vol(test::centred_grid({64, 64, 64}, glm::dvec3(1.0)), 0.0f);
    write_metaimage(dir + "/ct.mha", vol, MetaElementType::Short, true);
    CbctGeometry g = test::small_cbct(16, 12, 2.0);
    ProjectionEntry e;
    e.file = "p.exr";
    g.projections.push_back(e);
    write_geometry_json(dir + "/geometry.json", g);
    const std::string args = " --ct " + dir + "/ct.mha --geometry " + dir + "/geometry.json --out " + dir + "/out";
    const auto small = test::run_lungtrack("--memory-budget-gb 0.0005 drr" + args);
    EXPECT_EQ(small.exit_status, 2) << small.output;
    EXPECT_NE(small.output.find("ct.mha"), std::string::npos) << small.output;
    EXPECT_NE(small.output.find("memory"), std::string::npos) << small.output;
    const auto normal = test::run_lungtrack("drr" + args + " --memory-budget-gb=4");
    EXPECT_EQ(normal.exit_status, 0) << normal.output;
    const auto bad = test::run_lungtrack("drr" + args + " --memory-budget-gb x");
    EXPECT_EQ(bad.exit_status, 2) << bad.output;
    EXPECT_NE(bad.output.find("--memory-budget-gb"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace lt
