// gendp bundle (tools/support/policy_bundle.h) on the committed Hang Mug file: --set changes
// an inference-time key of the kept task config and nothing else; a key the weights depend
// on is refused and the file named.
#include "support/policy_bundle.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <string>
#include <vector>

#include "core/init_error.h"
#include "core/safetensors.h"
#include "tests/support/robot_test_assets.h"

namespace gendp::tools {
namespace {

namespace fs = std::filesystem;

const std::string kPolicy = test::repo_root() + "/policies/hang_mug.safetensors";

// The embedded config names repository-relative files; point them at this checkout.
std::vector<std::string> paths() {
  return {"robot.urdf=" + test::panda_urdf_path(),
          "refs=" + test::repo_root() + "/configs/refs/hang_mug_twin_parts.npy"};
}

fs::path scratch(const std::string& name) {
  return fs::temp_directory_path() / (name + std::to_string(::getpid()) + ".safetensors");
}

TEST(PolicyBundle, SetChangesTheSamplerAndKeepsEveryWeight) {
  const fs::path out = scratch("gendp_bundle_sampler");
  std::vector<std::string> set = paths();
  set.push_back("policy.diffusion.sampler=ddim");
  set.push_back("policy.diffusion.num_inference_steps=10");
  const PolicyBundle before = load_policy_bundle(kPolicy, 0, paths());
  ASSERT_NE(before.model->config().diffusion.num_inference_steps, 10);  // the file's is changed

  EXPECT_EQ(write_f16_bundle(kPolicy, out.string(), set),
            before.model->weights().parameter_count());
  const PolicyBundle after = load_policy_bundle(out.string(), 0, paths());
  EXPECT_EQ(after.model->config().diffusion.sampler, SamplerKind::kDdim);
  EXPECT_EQ(after.model->config().diffusion.num_inference_steps, 10);
  EXPECT_EQ(after.task.task, "hang_mug");
  for (const TensorSpec& s : policy_tensor_specs(before.model->config())) {
    const auto a = before.model->weights().tensor(s.name),
               b = after.model->weights().tensor(s.name);
    ASSERT_EQ(a.size(), b.size()) << s.name;
    for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << s.name << "[" << i << "]";
  }
  const SafetensorsFile file = SafetensorsFile::read(out.string());
  const auto it = file.metadata().find("gendp.bundle.overrides");
  ASSERT_NE(it, file.metadata().end());
  EXPECT_NE(it->second.find("policy.diffusion.num_inference_steps=10"), std::string::npos);
  // The committed file is itself an F16 bundle of a trained F32 file: the label says so.
  const auto src = file.metadata().find("gendp.bundle.source");
  ASSERT_NE(src, file.metadata().end());
  EXPECT_EQ(src->second.rfind("hang_mug.safetensors (F16), bundled from ", 0), 0u) << src->second;
  EXPECT_NE(src->second.find("(F32)"), std::string::npos) << src->second;
  fs::remove(out);
}

TEST(PolicyBundle, SetOfAKeyTheWeightsDependOnIsRefusedNamingTheFile) {
  const fs::path out = scratch("gendp_bundle_bad");
  std::vector<std::string> set = paths();
  set.push_back("policy.unet.kernel_size=3");
  try {
    write_f16_bundle(kPolicy, out.string(), set);
    FAIL() << "a kernel size the weights do not have was accepted";
  } catch (const InitError& e) {
    EXPECT_NE(std::string(e.what()).find("hang_mug.safetensors"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace gendp::tools
