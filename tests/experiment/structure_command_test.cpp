// `floc experiment structure` through the binary: the tables, the figures, structure.json.

#include <gtest/gtest.h>

#include <filesystem>

#include "app/cli_util.h"

namespace floc {
namespace {

TEST(StructureCommand, WritesTheTablesTheFiguresAndTheNearestCrystal) {
  const auto dir = test::scratch("structure-command");
  const auto r =
      test::floc("experiment structure " + test::scene_path("structure-ordered.toml") +
                 " --set start.equilibration=20 --set run.duration=20 -q -o " + dir.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string json = test::read_text(dir / "structure.json");
  EXPECT_NE(json.find("\"nearest\": \""), std::string::npos) << json;
  EXPECT_NE(json.find("\"crystal\": \""), std::string::npos) << json;
  EXPECT_NE(json.find("\"q6\": 0."), std::string::npos) << json;
  for (const char* f : {"fig-structure.png", "fig-structure.pdf", "fig-gr.svg", "run/gr.tsv"})
    EXPECT_GT(std::filesystem::file_size(dir / f), 500u) << f;
  const std::string table = test::read_text(dir / "run" / "structure.tsv");
  EXPECT_EQ(table.substr(0, table.find('\n')),
            "t\tE\tq_1\tq_2\tq_3\tpolar\tnematic\tradius_1\tradius_2\tradius_3\taxis_angle"
            "\tnn_mean\tnn_std\tq4\tq6");
}

}  // namespace
}  // namespace floc
