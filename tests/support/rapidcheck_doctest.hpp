// RapidCheck inside doctest: a property is one CHECK, and its counterexample
// is printed by RapidCheck on failure.
#pragma once

#include <doctest/doctest.h>
#include <rapidcheck.h>

#include <string>
#include <utility>

#define SHAPESAC_PROPERTY(description, ...) CHECK(rc::check(description, __VA_ARGS__))
