// summary.json is written and read with nlohmann::json: any text round-trips
// (the hand-written writer escaped only ", \ and newline, so a tab or a
// control character in a message made the file invalid JSON), numbers
// round-trip exactly, NaN is written as null and read as NaN.
#include <micropolar/core/summary.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

using micropolar::Summary;

TEST(Summary, TextAndNumbersRoundTrip)
{
  Summary           s;
  const std::string message = "tab\there, bell\a, quote \" backslash \\ newline\n, \x01 end";
  s.set("message", message);
  s.set("status", "failed");
  s.set("dimension", 3.);
  s.set_measure("third", 1. / 3.);
  s.set_measure("tiny", 4.9e-324);
  s.set_measure("not_a_number", std::numeric_limits<double>::quiet_NaN());
  s.set_measure("infinite", std::numeric_limits<double>::infinity());
  s.add_table_row("cycles", {{"h", 0.5}, {"error", 1e-3}});
  s.add_table_row("cycles", {{"h", 0.25}, {"error", 1.25e-4}});
  s.add_warning("a warning with \"quotes\"");

  const Summary r = Summary::from_json(s.to_json());
  EXPECT_EQ(r.text("message"), message);
  EXPECT_EQ(r.text("status"), "failed");
  EXPECT_EQ(r.number_entry("dimension"), 3.);
  EXPECT_EQ(r.measure("third"), 1. / 3.); // exactly: shortest round-trip digits
  EXPECT_EQ(r.measure("tiny"), 4.9e-324);
  EXPECT_TRUE(std::isnan(r.measure("not_a_number")));
  EXPECT_TRUE(std::isnan(r.measure("infinite"))); // JSON has no infinity: null
  ASSERT_EQ(r.table("cycles").size(), 2u);
  EXPECT_EQ(r.table("cycles")[1].at("error"), 1.25e-4);
  ASSERT_EQ(r.warnings().size(), 1u);
  EXPECT_EQ(r.warnings()[0], "a warning with \"quotes\"");
  EXPECT_EQ(r.to_json(), Summary::from_json(r.to_json()).to_json());
}

TEST(Summary, InvalidUtf8IsReplacedNotFatal)
{
  Summary s;
  s.set("parameter_file", std::string("caf\xe9.prm"));
  EXPECT_NO_THROW(Summary::from_json(s.to_json()));
}

TEST(Summary, MalformedFilesAreRefusedByName)
{
  EXPECT_THROW(Summary::from_json("{\"measures\": {\"x\": 1,}"), std::runtime_error);
  EXPECT_THROW(Summary::from_json("[1, 2]"), std::runtime_error);
  EXPECT_THROW(Summary::from_json("{\"measures\": {\"x\": \"one\"}}"), std::runtime_error);
  EXPECT_THROW(Summary::read("no_such_folder/summary.json"), std::runtime_error);
}
