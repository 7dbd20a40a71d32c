#include "verify/markup.hpp"

#include <gtest/gtest.h>

namespace uavform::verify {
namespace {

TEST(Markup, EscapeMarkupEscapesAndReplacesWhatXmlCannotHold) {
  EXPECT_EQ(EscapeMarkup("a&b<c>\"d\"'e'"), "a&amp;b&lt;c&gt;&quot;d&quot;&#39;e&#39;");
  EXPECT_EQ(EscapeMarkup("\xC3\xA9t\xC3\xA9"), "\xC3\xA9t\xC3\xA9");           // UTF-8 kept
  EXPECT_EQ(EscapeMarkup("a\xFF" "b"), "a\xEF\xBF\xBD" "b");                    // not UTF-8
  EXPECT_EQ(EscapeMarkup("a\x01" "b\tc\n"), "a\xEF\xBF\xBD" "b\tc\n");          // control character
  EXPECT_EQ(EscapeMarkup("\xC0\xAF"), "\xEF\xBF\xBD\xEF\xBF\xBD");             // overlong '/'
}

}  // namespace
}  // namespace uavform::verify
