// AtomicFile: the target only ever holds a complete version; no temporary file outlives the
// AtomicFile, whether it committed, was destroyed early, or unwound through an exception.
#include "scratch_dir.hpp"

#include <sphmix/io/atomic_file.hpp>

#include <catch2/catch.hpp>

#include <stdexcept>
#include <string>

using sphmix::AtomicFile;
using sphmix_test::read_file;
using sphmix_test::ScratchDir;

TEST_CASE("commit renames onto the target and leaves no temporary", "[io][atomic]") {
  ScratchDir dir("commit");
  const auto target = dir / "a/b/out.txt";  // parents do not exist yet
  {
    AtomicFile f(target);
    CHECK(f.temp_path().parent_path() == target.parent_path());
    CHECK(f.temp_path().filename().string().rfind("out.txt.tmp.", 0) == 0);
    f.write("hello ");
    f.write(std::string(3 * AtomicFile::buffer_capacity, 'x'));  // goes past the buffer
    f.write("world\n");
    // Before commit the target does not exist: readers never see a partial file.
    CHECK_FALSE(std::filesystem::exists(target));
    CHECK(std::filesystem::exists(f.temp_path()));
    f.commit();
    CHECK(f.committed());
    CHECK_THROWS_AS(f.write("more"), std::logic_error);
    CHECK_THROWS_AS(f.commit(), std::logic_error);
  }
  CHECK(read_file(target) == "hello " + std::string(3 * AtomicFile::buffer_capacity, 'x') + "world\n");
  CHECK(dir.files() == std::vector<std::string>{"a/b/out.txt"});
}

TEST_CASE("destruction without commit keeps the old content and removes the temporary", "[io][atomic]") {
  ScratchDir dir("abort");
  const auto target = dir / "state.txt";
  sphmix::write_file_atomically(target, "old complete content\n");

  SECTION("plain destruction") {
    {
      AtomicFile f(target);
      f.write("new but unfinished");
      CHECK(std::filesystem::exists(f.temp_path()));
    }
  }
  SECTION("exception while writing") {
    std::filesystem::path temp;
    try {
      AtomicFile f(target);
      temp = f.temp_path();
      f.write("new but unfinished");
      throw std::runtime_error("simulated failure");
    } catch (const std::runtime_error& e) {
      CHECK(std::string(e.what()) == "simulated failure");
    }
    CHECK_FALSE(temp.empty());
    CHECK_FALSE(std::filesystem::exists(temp));
  }
  SECTION("moved-from object does not remove the new owner's file") {
    AtomicFile a(target);
    a.write("moved ");
    AtomicFile b(std::move(a));
    b.write("content\n");
    b.commit();
    CHECK(read_file(target) == "moved content\n");
    CHECK(dir.files() == std::vector<std::string>{"state.txt"});
    return;
  }
  CHECK(read_file(target) == "old complete content\n");
  CHECK(dir.files() == std::vector<std::string>{"state.txt"});
}

TEST_CASE("commit replaces an existing file", "[io][atomic]") {
  ScratchDir dir("replace");
  const auto target = dir / "x.csv";
  sphmix::write_file_atomically(target, "v1\n");
  sphmix::write_file_atomically(target, "v2\n");
  CHECK(read_file(target) == "v2\n");
  CHECK(dir.files() == std::vector<std::string>{"x.csv"});
}

TEST_CASE("errors name the path and the system error", "[io][atomic]") {
  ScratchDir dir("errors");
  sphmix_test::write_plain(dir / "plain", "a file, not a directory");
  const auto bad = dir / "plain/sub/out.txt";
  try {
    AtomicFile f(bad);
    FAIL("expected an exception");
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    INFO(msg);
    CHECK(msg.find((dir / "plain").string()) != std::string::npos);
    CHECK(msg.find("Not a directory") != std::string::npos);
  }
  CHECK_THROWS_AS(AtomicFile(dir.path() / ""), std::runtime_error);  // no file name
  CHECK(dir.files() == std::vector<std::string>{"plain"});
}

TEST_CASE("a failed rename leaves the old content and no temporary", "[io][atomic]") {
  ScratchDir dir("rename");
  // A directory where the file should go: rename(file, non-empty dir) fails.
  std::filesystem::create_directories(dir / "target/inner");
  {
    AtomicFile f(dir / "target");
    f.write("data");
    CHECK_THROWS_WITH(f.commit(), Catch::Contains("rename") && Catch::Contains((dir / "target").string()));
    CHECK_FALSE(f.committed());
  }
  CHECK(std::filesystem::is_directory(dir / "target/inner"));
  CHECK(dir.files().empty());
}
