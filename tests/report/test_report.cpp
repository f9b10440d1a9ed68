#include <gtest/gtest.h>
TEST(Eval, Placeholder) {}
