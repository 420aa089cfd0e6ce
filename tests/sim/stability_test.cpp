#include "sim/stability.hpp"
#include <gtest/gtest.h>
TEST(Stability, Placeholder) {}
