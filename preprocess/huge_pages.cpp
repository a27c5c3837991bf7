#include "preprocess/huge_pages.h"

namespace ps {
namespace {

constinit thread_local int scopes = 0;  // constant-initialized: operator new may run before main

}  // namespace

bool huge_pages_wanted() { return scopes > 0; }

HugePagesScope::HugePagesScope() { ++scopes; }
HugePagesScope::~HugePagesScope() { --scopes; }

}  // namespace ps
