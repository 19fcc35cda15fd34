// The one rule for names that come from input files and become path components
// (common/names.h): what passes, what is refused and why, and names made from file names.
#include "common/names.h"

#include <gtest/gtest.h>

#include <string>

#include "common/error.h"

namespace alvinn {
namespace {

TEST(Names, PlainNamesPassAndPathsDoNot) {
  for (const char* ok : {"oval", "my scenario", "a.net.xml", "_x", "9-b+c"})
    EXPECT_TRUE(is_plain_name(ok)) << ok << ": " << name_problem(ok);
  struct Case {
    std::string name, problem;
  };
  for (const Case& c :
       {Case{"", "is empty"}, Case{"/some/dir/victim", "path separator '/'"},
        Case{"../../somewhere/f", "path separator '/'"}, Case{"..", "starts with '.'"},
        Case{".hidden", "starts with '.'"}, Case{"-rf", "starts with '-'"},
        Case{"a\\b", "path separator '\\'"}, Case{"a,b", "contains ','"},
        Case{"host:1", "contains ':'"}, Case{"new\nline", "contains byte 0x0a"},
        Case{"trailing ", "ends with a space"},
        Case{std::string(kMaxNameLength + 1, 'a'), "characters long"}}) {
    EXPECT_NE(name_problem(c.name).find(c.problem), std::string::npos)
        << "'" << c.name << "': " << name_problem(c.name);
  }
}

TEST(Names, TheErrorNamesTheSourceTheNameAndTheRule) {
  try {
    check_plain_name("/etc/victim", "scenario name", "bad.toml");
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("bad.toml: scenario name '/etc/victim' is not a plain name: it contains "
                      "the path separator '/'",
                      0),
              0u)
        << m;
  }
  EXPECT_NO_THROW(check_plain_name("oval", "scenario name", "oval.toml"));
  // Control bytes are not echoed into the message.
  EXPECT_EQ(plain_name_message("a\x1b[2Jb", "name").find('\x1b'), std::string::npos);
}

TEST(Names, NamesMadeFromFileNamesArePlain) {
  for (const std::string& text :
       {std::string(), std::string("my net.net.xml"), std::string("../x"), std::string(".hidden"),
        std::string("a,b:c"), std::string("trailing  "), std::string(300, 'z')}) {
    const std::string n = plain_name_from(text);
    EXPECT_TRUE(is_plain_name(n)) << "'" << text << "' -> '" << n << "': " << name_problem(n);
  }
  EXPECT_EQ(plain_name_from("city.net.xml"), "city.net.xml");
  EXPECT_EQ(plain_name_from("../x"), "_.._x");
  EXPECT_EQ(plain_name_from("a,b:c"), "a_b_c");
}

}  // namespace
}  // namespace alvinn
