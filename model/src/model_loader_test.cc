#include "riderless/model/model_loader.h"

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "riderless/model/analysis.h"

namespace riderless::model {
namespace {

std::string Benchmark() { return BicycleFileText("bench", BenchmarkParameters()); }

// Expect ParseBicycleFile(text) to throw std::invalid_argument mentioning every fragment.
void ExpectError(const std::string& text, std::initializer_list<const char*> fragments) {
  try {
    ParseBicycleFile(text, "my_bike.json");
    FAIL() << "expected an error for: " << text;
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("my_bike.json"), std::string::npos) << what;
    for (const char* f : fragments) EXPECT_NE(what.find(f), std::string::npos) << what;
  }
}

std::string With(const std::string& key, const nlohmann::json& value) {
  nlohmann::json doc = nlohmann::json::parse(Benchmark());
  if (value.is_discarded()) {
    doc.erase(key);
  } else {
    doc[key] = value;
  }
  return doc.dump();
}

TEST(ModelLoaderTest, NamedModels) {
  EXPECT_EQ(LoadModel("paper").name(), "paper");
  EXPECT_TRUE(LoadModel("paper").SameAs(PaperPrototype()));
  EXPECT_EQ(LoadModel("benchmark").name(), "benchmark");
}

TEST(ModelLoaderTest, FileRoundTripsTheBenchmark) {
  const std::string path = std::string(RIDERLESS_MODEL_TESTDATA) + "/benchmark.json";
  const BicycleFile f = LoadBicycleFile(path);
  EXPECT_EQ(f.name, "benchmark-file");
  const LpvModel from_file = LoadModel(path);
  EXPECT_EQ(from_file.name(), "benchmark-file");
  const LpvModel built = WhippleModel(BenchmarkParameters(), "benchmark-file");
  EXPECT_TRUE(from_file.SameAs(built, 1e-14));
  EXPECT_NEAR(*WeaveSpeed(from_file), 4.29238253634111, 1e-9);

  const BicycleFile g = ParseBicycleFile(Benchmark(), "x/bench.json");
  EXPECT_EQ(g.name, "bench");
}

TEST(ModelLoaderTest, NameDefaultsToFileStem) {
  nlohmann::json doc = nlohmann::json::parse(Benchmark());
  doc.erase("name");
  EXPECT_EQ(ParseBicycleFile(doc.dump(), "/a/b/city_bike.json").name, "city_bike");
}

TEST(ModelLoaderTest, BadFilesNameFileKeyAndExpectation) {
  ExpectError("{ not json", {"not valid JSON"});
  ExpectError("[1, 2]", {"array", "expected an object"});
  ExpectError(With("mB", nlohmann::json(nlohmann::json::value_t::discarded)),
              {"missing key 'mB'"});
  ExpectError(With("mB", "85"), {"'mB'", "string", "expected a number"});
  ExpectError(With("mB", -85.0), {"'mB'", "positive mass"});
  ExpectError(With("rR", 0.0), {"'rR'", "positive"});
  ExpectError(With("w", -1.0), {"'w'", "wheelbase"});
  ExpectError(With("IBxz", 100.0), {"body B", "positive definite"});
  ExpectError(With("IBzx", 1.0), {"unknown key 'IBzx'"});
  ExpectError(With("name", 3), {"'name'", "string"});
}

TEST(ModelLoaderTest, MissingFileIsARuntimeError) {
  try {
    LoadModel("/nonexistent/bike.json");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/bike.json"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("'paper'"), std::string::npos);
  }
}

}  // namespace
}  // namespace riderless::model
