// Packet typed access and the TypeRegistry.

#include "engine/runtime/packet.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "engine/runtime/type_registry.h"

namespace rir_test {
struct Rig {
  int cameras = 0;
};
struct RigFrame {
  int tick = 0;
};
}  // namespace rir_test
RIR_DECLARE_TYPE_KEY(rir_test::Rig, "test.Rig");
RIR_DECLARE_TYPE_KEY(rir_test::RigFrame, "test.RigFrame");

namespace rir {
namespace {

using rir_test::Rig;
using rir_test::RigFrame;

class PacketTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // Human names make messages readable; the global registry is where
    // Packet looks them up.
    ASSERT_TRUE(TypeRegistry::Global()
                    .Register({"test.Rig", "camera rig", {}, {}})
                    .ok());
  }
};

TEST_F(PacketTest, MakeGetShareAt) {
  Packet p = Packet::Make(Rig{4}, 7, 0.25);
  EXPECT_FALSE(p.IsEmpty());
  EXPECT_EQ(p.type_key(), "test.Rig");
  EXPECT_EQ(p.tick(), 7);
  EXPECT_DOUBLE_EQ(p.timestamp_s(), 0.25);
  StatusOr<const Rig*> rig = p.Get<Rig>();
  ASSERT_TRUE(rig.ok()) << rig.status();
  EXPECT_EQ((*rig)->cameras, 4);
  StatusOr<std::shared_ptr<const Rig>> shared = p.Share<Rig>();
  ASSERT_TRUE(shared.ok());
  EXPECT_EQ(shared->get(), *rig);  // same payload, no copy
  Packet later = p.At(9, 0.3);
  EXPECT_EQ(later.tick(), 9);
  EXPECT_EQ(later.raw().get(), p.raw().get());
  EXPECT_EQ(Packet::Make(2.5).tick(), kSideTick);
}

TEST_F(PacketTest, WrongTypeNamesBothKeys) {
  Packet frame = Packet::Make(RigFrame{3}, 3, 0.1);
  StatusOr<const Rig*> rig = frame.Get<Rig>();
  EXPECT_EQ(rig.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(rig.status().message(),
            "expected test.Rig (camera rig), got test.RigFrame");
  EXPECT_EQ(Packet::Make(1.0).Get<std::string>().status().message(),
            "expected std.string (text), got std.double (floating-point "
            "number)");
}

TEST_F(PacketTest, EmptyPacketFailsClearly) {
  Packet empty;
  EXPECT_TRUE(empty.IsEmpty());
  StatusOr<const Rig*> rig = empty.Get<Rig>();
  EXPECT_EQ(rig.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(rig.status().message(),
            "expected test.Rig (camera rig), got an empty packet");
}

TEST(TypeRegistryTest, StandardKeysAreRegistered) {
  const TypeRegistry& types = TypeRegistry::Global();
  for (const char* key : {"std.bool", "std.int64", "std.double", "std.string",
                          "std.vector<double>", "std.vector<string>"}) {
    EXPECT_TRUE(types.Has(key)) << key;
  }
  EXPECT_EQ(types.Describe("std.vector<double>"),
            "std.vector<double> (list of numbers)");
  EXPECT_EQ(types.Describe("unknown.Key"), "unknown.Key");
  EXPECT_EQ(types.Describe("*"), "* (any type)");
}

TEST(TypeRegistryTest, RegisterTwiceOnlyWithSameName) {
  TypeRegistry types;
  ASSERT_TRUE(types.Register({"a.B", "a bee", {}, {}}).ok());
  EXPECT_TRUE(types.Register({"a.B", "a bee", {}, {}}).ok());
  Status s = types.Register({"a.B", "another bee", {}, {}});
  EXPECT_EQ(s.code(), StatusCode::kAlreadyExists);
  EXPECT_EQ(s.message(),
            "payload type a.B is already registered as 'a bee'; cannot "
            "register it again as 'another bee'");
  EXPECT_EQ(types.Register({"", "x", {}, {}}).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(types.Register({"*", "x", {}, {}}).code(),
            StatusCode::kInvalidArgument);
  ASSERT_TRUE(types.Register({"a.A", "", {}, {}}).ok());
  EXPECT_EQ(types.Keys(), (std::vector<std::string>{"a.A", "a.B"}));
  EXPECT_EQ(types.Find("a.C"), nullptr);
  EXPECT_EQ(types.Find("a.B")->human_name, "a bee");
}

TEST(TypeRegistryTest, SaveAndLoadRoundTrip) {
  TypeRegistry types;
  TypeInfo info;
  info.key = "std.double";
  info.human_name = "number";
  info.save = [](const Packet& p, const std::string& path) -> Status {
    RIR_ASSIGN_OR_RETURN(const double* x, p.Get<double>());
    std::ofstream(path) << *x;
    return Status::Ok();
  };
  info.load = [](const std::string& path) -> StatusOr<Packet> {
    double x = 0.0;
    std::ifstream in(path);
    if (!(in >> x)) return DataLossError("no number in " + path);
    return Packet::Make(x);
  };
  ASSERT_TRUE(types.Register(info).ok());
  const std::string path =
      (std::filesystem::temp_directory_path() / "rir_packet_test.txt").string();
  ASSERT_TRUE(types.Save(Packet::Make(0.125, 3), path).ok());
  StatusOr<Packet> back = types.Load("std.double", path);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->tick(), kSideTick);
  EXPECT_DOUBLE_EQ(*back->Get<double>().value(), 0.125);
  std::remove(path.c_str());
  StatusOr<Packet> gone = types.Load("std.double", path);
  EXPECT_EQ(gone.status().code(), StatusCode::kDataLoss);
  EXPECT_NE(gone.status().ToString().find("loading std.double from"),
            std::string::npos);

  ASSERT_TRUE(types.Register({"a.NoIo", "", {}, {}}).ok());
  EXPECT_EQ(types.Load("a.NoIo", path).status().code(),
            StatusCode::kUnimplemented);
  EXPECT_EQ(types.Load("a.Unknown", path).status().code(),
            StatusCode::kNotFound);
  EXPECT_EQ(types.Save(Packet(), path).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(types.Save(Packet::Make(std::string("x")), path).code(),
            StatusCode::kNotFound);
}

}  // namespace
}  // namespace rir
