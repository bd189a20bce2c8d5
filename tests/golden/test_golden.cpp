// Golden: regenerating the shipped kernel sets gives the committed bytes of generated/, in
// this process and in a forked one that created unrelated GiNaC symbols first (GiNaC's term
// order follows symbol serial numbers; ours must not).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <random>
#include <sstream>

#include "flexkane/generator/derivation.hpp"
#include "flexkane/generator/emit.hpp"

namespace fg = flexkane::gen;

namespace {

// The shipped sets as the build lists them ("present:2:3,present-sym:2:3:TRn,..."), read by
// the same model_id parser the build's name tool uses.
std::vector<flexkane::ModelId> shipped() {
  std::vector<flexkane::ModelId> out;
  std::stringstream ss(FLEXKANE_SHIPPED_MODELS);
  for (std::string item; std::getline(ss, item, ',');) out.push_back(flexkane::parse_model_entry(item));
  return out;
}

std::string committed(const fg::EmittedKernelSet& set, const std::string& file) {
  const std::string path = std::string(FLEXKANE_SOURCE_DIR) + "/generated/" + set.directory + "/" + file;
  std::ifstream f(path, std::ios::binary);
  EXPECT_TRUE(f.good()) << "missing " << path;
  std::ostringstream o;
  o << f.rdbuf();
  return o.str();
}

// Where two texts first differ, for the failure message.
std::string first_difference(const std::string& a, const std::string& b) {
  std::size_t i = 0;
  while (i < a.size() && i < b.size() && a[i] == b[i]) ++i;
  const std::size_t line = static_cast<std::size_t>(std::count(a.begin(), a.begin() + static_cast<long>(i), '\n')) + 1;
  return "first difference at line " + std::to_string(line) + "; regenerate with `cmake --build build --target regenerate-kernels`";
}

TEST(Golden, RegeneratingTheShippedSetsGivesTheCommittedBytes) {
  for (const auto& spec : shipped()) {
    const auto set = fg::emit_kernel_set(spec);
    const std::string want = committed(set, set.file_name);
    EXPECT_TRUE(set.text == want) << spec.canonical() << ": " << first_difference(set.text, want);
    // Its header fk_<model>.h (issue 28), emitted with it.
    const std::string header = fg::kernel_set_header(set), want_header = committed(set, fg::header_file_name(set));
    EXPECT_TRUE(header == want_header) << spec.canonical() << " header: " << first_difference(header, want_header);
  }
}

TEST(Golden, GenerationIsRepeatableInOneProcess) {
  flexkane::ModelId spec;
  const auto a = fg::emit_kernel_set(spec);
  const auto b = fg::emit_kernel_set(spec);
  EXPECT_EQ(a.text, b.text);
}

TEST(Golden, SameBytesInAProcessThatCreatedOtherSymbolsFirst) {
  char tmpl[] = "/tmp/flexkane-golden-XXXXXX";
  const int fd = mkstemp(tmpl);
  ASSERT_GE(fd, 0);
  close(fd);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    // Unrelated symbols and expressions, created in a shuffled order, shift every serial.
    std::mt19937 rng(42);
    std::vector<GiNaC::symbol> junk;
    for (int i = 0; i < 500; ++i) junk.emplace_back("junk" + std::to_string(rng() % 1000));
    std::shuffle(junk.begin(), junk.end(), rng);
    GiNaC::ex e = 0;
    for (int i = 0; i < 200; ++i) e += junk[rng() % junk.size()] * junk[rng() % junk.size()];
    e = e.expand();
    // A derivation of another model first, too.
    flexkane::ModelId other;
    other.variant = flexkane::Variant::classical;
    other.n_stretch = 1;
    other.n_bending = 4;
    fg::Derivation d(other);
    flexkane::ModelId spec;
    const auto set = fg::emit_kernel_set(spec);
    std::ofstream f(tmpl, std::ios::binary);
    f << set.text;
    f.close();
    _exit(f ? 0 : 1);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  std::ifstream f(tmpl, std::ios::binary);
  std::ostringstream o;
  o << f.rdbuf();
  unlink(tmpl);
  flexkane::ModelId spec;
  const auto set = fg::emit_kernel_set(spec);
  EXPECT_TRUE(o.str() == committed(set, set.file_name)) << first_difference(o.str(), committed(set, set.file_name));
}

// The header names the generator version and the model, and carries no timestamp or path.
TEST(Golden, HeaderNamesVersionAndModelWithoutTimestampOrPath) {
  flexkane::ModelId spec;
  spec.variant = flexkane::Variant::present_sym;
  const auto set = fg::emit_kernel_set(spec);
  const std::string head = set.text.substr(0, set.text.find("#include"));
  EXPECT_NE(head.find("GENERATED FILE - DO NOT EDIT"), std::string::npos);
  EXPECT_NE(head.find(flexkane::kGeneratorVersion), std::string::npos);
  EXPECT_NE(head.find("variant present-sym, 2 stretch modes, 3 bending modes"), std::string::npos);
  EXPECT_EQ(set.text.find(FLEXKANE_SOURCE_DIR), std::string::npos);
  EXPECT_EQ(set.text.find("/tmp"), std::string::npos);
  for (const char* word : {"2025", "2026", "2027", "__DATE__", "__TIME__"}) EXPECT_EQ(head.find(word), std::string::npos) << word;
}

// Lossless constants: exact rationals, never a truncated decimal.
TEST(Golden, ConstantsAreExactRationals) {
  const auto set = fg::emit_kernel_set(flexkane::ModelId{});
  EXPECT_EQ(set.text.find("0.333"), std::string::npos);
  EXPECT_EQ(set.text.find("pow("), std::string::npos);
}

}  // namespace
