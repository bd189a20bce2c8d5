// The model identity (model_id/): every name of a kernel set comes from one definition, and
// the shipped kernels carry the names and hash that definition gives them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <set>

#include "flexkane/kernels.hpp"
#include "flexkane/model_id.hpp"

namespace {

using flexkane::LoadSet;
using flexkane::ModelId;
using flexkane::ModelIdError;
using flexkane::Variant;

std::vector<LoadSet> every_load_set() {
  std::vector<LoadSet> v;
  for (int bits = 0; bits < 16; ++bits)
    v.push_back({(bits & 1) != 0, (bits & 2) != 0, (bits & 4) != 0, (bits & 8) != 0});
  return v;
}

TEST(ModelId, NamesOfASet) {
  ModelId id{.variant = Variant::present_sym, .n_stretch = 2, .n_bending = 3, .loads = {true, false, true}};
  EXPECT_EQ(id.directory_name(), "present-sym_2x3_TRn");
  EXPECT_EQ(id.symbol_prefix(), "present_sym_2x3_TRn");
  EXPECT_EQ(id.source_file_name(), "fk_present_sym_2x3_TRn.cpp");
  EXPECT_EQ(id.load_list(), "T Rn1 Rn2");
  EXPECT_EQ(id.loads_argument(), "T,Rn");
  EXPECT_EQ(id.canonical(), "variant=present-sym stretch=2 bending=3 loads=T Rn1 Rn2");
  EXPECT_EQ(id.describe(), "present-sym 2x3 (loads T,Rn)");
  EXPECT_EQ(id.generator_arguments(), (std::vector<std::string>{"--variant", "present-sym", "--stretch", "2",
                                                                 "--bending", "3", "--loads", "T,Rn"}));
  const ModelId full{};  // every load term: no suffix, no --loads
  EXPECT_EQ(full.directory_name(), "present_2x3");
  EXPECT_EQ(full.generator_arguments().size(), 6u);
  ModelId none = full;
  none.loads = {false, false, false};
  EXPECT_EQ(none.directory_name(), "present_2x3_free");
  EXPECT_EQ(none.load_list(), "none");
  EXPECT_EQ(none.loads_argument(), "none");
  // Gravity and a tip body (issue 27): named only when a set has them.
  ModelId pendulum{.variant = Variant::present, .n_stretch = 2, .n_bending = 3, .loads = {true, false, false, true}, .tip = true};
  EXPECT_EQ(pendulum.directory_name(), "present_2x3_TG_tip");
  EXPECT_EQ(pendulum.load_list(), "T gx gy");
  EXPECT_EQ(pendulum.canonical(), "variant=present stretch=2 bending=3 loads=T gx gy bodies=tip");
  EXPECT_EQ(pendulum.generator_arguments(), (std::vector<std::string>{"--variant", "present", "--stretch", "2", "--bending",
                                                                       "3", "--loads", "T,G", "--tip"}));
  EXPECT_EQ(flexkane::parse_model_entry("present:2:3:TG:tip"), pendulum);
  ModelId tip_only = full;
  tip_only.tip = true;
  EXPECT_EQ(tip_only.directory_name(), "present_2x3_tip");
  EXPECT_EQ(flexkane::parse_model_entry("present:2:3:all:tip"), tip_only);
  EXPECT_EQ(flexkane::parse_loads("all,G"), (LoadSet{true, true, true, true}));
  // A distributed load (slot D, issue 27): its own suffix letter, symbols and --loads item.
  ModelId wind{.variant = Variant::present, .n_stretch = 1, .n_bending = 3, .loads = {false, false, false, false, false, true}};
  EXPECT_EQ(wind.directory_name(), "present_1x3_D");
  EXPECT_EQ(wind.load_list(), "Da1 Da2 Dn1 Dn2");
  EXPECT_EQ(wind.loads_argument(), "D");
  EXPECT_EQ(flexkane::parse_model_entry("present:1:3:D"), wind);
  EXPECT_EQ(flexkane::parse_loads("T,D"), (LoadSet{true, false, false, false, false, true}));
  ModelId all_d = full;
  all_d.loads.distributed = true;
  EXPECT_EQ(all_d.directory_name(), "present_2x3_TRaRnD");
  EXPECT_EQ(flexkane::parse_model_entry("present:2:3:TRaRnD"), all_d);
}

// Every name is distinct for distinct identities, and each parser inverts its printer.
TEST(ModelId, NamesAreDistinctAndParseBack) {
  std::set<std::string> dirs, prefixes, hashes;
  int count = 0;
  for (const auto& v : flexkane::variants())
    for (const LoadSet& l : every_load_set())
      for (bool tip : {false, true})
      for (int s : {0, 2, 12})
        for (int b : {1, 3, 21}) {
          const ModelId id{.variant = v.variant, .n_stretch = s, .n_bending = b, .loads = l, .tip = tip};
          ++count;
          dirs.insert(id.directory_name());
          prefixes.insert(id.symbol_prefix());
          hashes.insert(id.hash());
          EXPECT_EQ(flexkane::parse_variant(id.variant_name()), v.variant);
          EXPECT_EQ(flexkane::parse_loads(id.loads_argument()), l) << id.loads_argument();
          std::string entry = id.variant_name() + ":" + std::to_string(s) + ":" + std::to_string(b);
          ModelId bare = id;
          bare.tip = false;
          const std::string loads = bare.load_suffix();
          if (!loads.empty()) entry += ":" + loads.substr(1);
          if (tip) entry += (loads.empty() ? ":all" : "") + std::string(":tip");
          EXPECT_EQ(flexkane::parse_model_entry(entry), id) << entry;
        }
  EXPECT_EQ(static_cast<int>(dirs.size()), count);
  EXPECT_EQ(static_cast<int>(prefixes.size()), count);
  EXPECT_EQ(static_cast<int>(hashes.size()), count);
}

TEST(ModelId, BadInputIsRefusedWithWhatWasExpected) {
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const ModelIdError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(message([] { flexkane::parse_variant("presnt"); }).find("expected present | present-sym"), std::string::npos);
  EXPECT_NE(message([] { flexkane::parse_loads("T,Rx"); }).find("'Rx'"), std::string::npos);
  EXPECT_NE(message([] { flexkane::parse_loads(""); }).find("expected"), std::string::npos);
  EXPECT_NE(message([] { flexkane::validate(ModelId{.n_stretch = 41, .loads = {}}); }).find("expected 0..40"), std::string::npos);
  EXPECT_NE(message([] { flexkane::validate(ModelId{.n_bending = 0, .loads = {}}); }).find("expected 1..40"), std::string::npos);
  for (const char* bad : {"present", "present:2", "present:2:3:T:x", "present:a:3", "present:-1:3", "present:2:3:RnT",
                          "present:2:3:", "present:2:41", "present:1234:1"})
    EXPECT_NE(message([&] { flexkane::parse_model_entry(bad); }), "(no error)") << bad;
  EXPECT_NO_THROW(flexkane::validate(ModelId{.n_stretch = 0, .n_bending = 40, .loads = {}}));
}

// FNV-1a 64 of known texts (the published test vectors of the hash).
// A tapered beam (issue 27, docs/tapered.md): one flag, its own names, parsed back; a model without
// it keeps the names and hash it had (the shipped sets do not change).
TEST(ModelId, ATaperedBeamHasItsOwnNames) {
  ModelId uniform;
  ModelId tapered = uniform;
  tapered.taper = true;
  EXPECT_EQ(tapered.directory_name(), "present_2x3_taper");
  EXPECT_EQ(tapered.symbol_prefix(), "present_2x3_taper");
  EXPECT_NE(tapered.hash(), uniform.hash());
  EXPECT_EQ(uniform.canonical().find("taper"), std::string::npos);
  EXPECT_NE(tapered.canonical().find("beam=tapered"), std::string::npos);
  const auto args = tapered.generator_arguments();
  EXPECT_EQ(args.back(), "--taper");
  EXPECT_EQ(flexkane::parse_model_entry("present:2:3:all:taper"), tapered);
  tapered.tip = true;
  tapered.loads = flexkane::parse_loads("T,G");
  EXPECT_EQ(tapered.directory_name(), "present_2x3_TG_tip_taper");
  EXPECT_EQ(flexkane::parse_model_entry("present:2:3:TG:tip+taper"), tapered);
  EXPECT_THROW(flexkane::parse_model_entry("present:2:3:all:tapered"), ModelIdError);
  EXPECT_THROW(flexkane::parse_model_entry("present:2:3:all:+taper"), ModelIdError);
}

TEST(ModelId, Fnv1aMatchesItsReferenceVectors) {
  EXPECT_EQ(flexkane::fnv1a_hex(""), "cbf29ce484222325");
  EXPECT_EQ(flexkane::fnv1a_hex("a"), "af63dc4c8601ec8c");
  EXPECT_EQ(flexkane::fnv1a_hex("foobar"), "85944171f73967e8");
}

// The shipped kernels were named by the generator from the same identity the runtime
// computes from their metadata: prefix and hash agree for every set.
TEST(ModelId, ShippedKernelsCarryTheirIdentitysNamesAndHash) {
  const auto shipped = flexkane::shipped_kernels();
  ASSERT_FALSE(shipped.empty());
  for (const fk_model_info* info : shipped) {
    ModelId id{.variant = flexkane::parse_variant(info->variant), .n_stretch = info->n_stretch,
               .n_bending = info->n_bending, .loads = {false, false, false}};
    for (int i = 0; i < info->n_loads; ++i) {
      const char* l = info->load_names[i];
      if (std::strcmp(l, "T") == 0) id.loads.torque = true;
      if (std::strcmp(l, "Ra1") == 0) id.loads.force_a = true;
      if (std::strcmp(l, "Rn1") == 0) id.loads.force_n = true;
    }
    EXPECT_STREQ(info->model, id.symbol_prefix().c_str());
    EXPECT_STREQ(info->model_hash, id.hash().c_str()) << info->model;
    EXPECT_STREQ(info->generator_version, flexkane::kGeneratorVersion) << info->model;
    EXPECT_EQ(flexkane::find_shipped_kernel(id.symbol_prefix()), info);
  }
}

}  // namespace

// Damping is a term of the identity (issue 27, docs/damping.md): its own suffix, canonical text,
// generator flag and entry form, and a model without it keeps its names and hash.
TEST(ModelId, DampingHasItsOwnNamesAndParsesBack) {
  flexkane::ModelId bare = flexkane::parse_model_entry("present:2:3");
  flexkane::ModelId d = flexkane::parse_model_entry("present:2:3:all:damp");
  EXPECT_FALSE(bare.damping);
  EXPECT_TRUE(d.damping);
  EXPECT_EQ(d.directory_name(), "present_2x3_damp");
  EXPECT_NE(d.hash(), bare.hash());
  EXPECT_EQ(bare.canonical().find("damping"), std::string::npos);
  const std::vector<std::string> args = d.generator_arguments();
  EXPECT_NE(std::find(args.begin(), args.end(), "--damping"), args.end());
  const flexkane::ModelId both = flexkane::parse_model_entry("present-sym:1:3:H:hub+tip+damp");
  EXPECT_TRUE(both.hub && both.tip && both.damping);
  EXPECT_EQ(both.load_suffix(), "_H_hub_tip_damp");
  EXPECT_THROW(flexkane::parse_model_entry("present:2:3:all:wet"), flexkane::ModelIdError);
  EXPECT_THROW(flexkane::parse_model_entry("present:2:3:all:tip+damp+damp"), flexkane::ModelIdError);
}
