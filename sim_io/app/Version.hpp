#pragma once
// The build's identity: CMake's project version and the git commit built, "0.1.0+g<12 hex>", with
// ".dirty" when tracked files differed from that commit ("+unknown" outside a git checkout).
// `PROGRAM --version` prints it and every summary.json records it as "version" (one string, one
// source: the file cmake/SlipnavVersion.cmake regenerates on every build, rewritten only when it
// changes, so an unchanged tree recompiles nothing).
namespace slipnav::app {

const char* build_version();

}  // namespace slipnav::app
