#include "render/render_job.hpp"
#include "io/bad_input.hpp"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cstdlib>
#include <fstream>
#include <iterator>

#include "render_test_util.hpp"

namespace uavform::render {
namespace {

namespace fs = std::filesystem;

RenderJob SmallJob(const fs::path& dir) {
  fs::create_directories(dir);
  test::WriteHandRun(dir, {{"L", true, 0, {0, 0, 500}, {30, 0, 0}, 0, 0, 0.09, 0},
                           {"f", false, 1, {-10, 10, 500}, {30, -2, 0}, 0, -0.07, 0.09, -0.2}},
                     {{-10, 8, 0}});
  RenderJob j;
  j.run_dir = dir;
  j.out_dir = dir / "out";
  j.options.width = 160;
  j.options.height = 96;
  j.fps = 5;  // 2 s -> frames 0..10
  return j;
}

TEST(RenderJob, WritesEveryFrameAndTheStillsWithNoTemporaryFilesLeft) {
  const test::TempDir dir("job");
  const RenderJob j = SmallJob(dir);
  const RenderReport r = RunRenderJob(j);
  EXPECT_EQ(FrameCount(0.0, 2.0, 5.0), 11);
  EXPECT_EQ(r.frames, 22);
  for (const char* v : {"inertial", "relative"}) {
    for (int k = 0; k <= 10; ++k) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%06d.png", k);
      const RgbImage img = ReadPng(j.out_dir / "frames" / v / name);
      EXPECT_EQ(img.width, 160);
      EXPECT_EQ(img.height, 96);
    }
    EXPECT_EQ(ReadPng(j.out_dir / (std::string(v) + ".png")).width, 240);  // stills are 1.5x
  }
  for (const auto& e : fs::recursive_directory_iterator(j.out_dir)) {
    EXPECT_NE(e.path().filename().string()[0], '.') << e.path();
  }
}

TEST(RenderJob, ShardsPartitionTheFrames) {
  const test::TempDir dir("shard");
  RenderJob j = SmallJob(dir);
  j.views = {View::kInertial};
  j.stills = false;
  j.shard_count = 3;
  int total = 0;
  for (int k = 0; k < 3; ++k) {
    j.shard_index = k;
    total += RunRenderJob(j).frames;
  }
  EXPECT_EQ(total, 11);
  int files = 0;
  for (const auto& e : fs::directory_iterator(j.out_dir / "frames" / "inertial")) files += e.is_regular_file();
  EXPECT_EQ(files, 11);
  j.shard_index = 0;
  j.shard_count = 1;
  j.first_frame = 4;
  j.end_frame = 6;
  EXPECT_EQ(RunRenderJob(j).frames, 2);
}

TEST(RenderJob, ClearErrors) {
  const test::TempDir dir("joberr");
  RenderJob j = SmallJob(dir);
  j.views = {View::kInertial};
  j.stills = false;
  // A file where the output folder should be.
  std::ofstream(dir / "blocked") << "x";
  j.out_dir = dir / "blocked" / "out";
  try {
    RunRenderJob(j);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot create output folder"), std::string::npos) << e.what();
  }
  // --video with only some frames.
  j.out_dir = dir / "out";
  j.video = true;
  j.first_frame = 1;
  EXPECT_THROW(RunRenderJob(j), BadInput);
  // --frames outside the run, or empty. SmallJob renders 2 s at 5 fps: 11 frames.
  j.video = false;
  j.first_frame = 11;
  try {
    RunRenderJob(j);
    ADD_FAILURE() << "expected an out-of-range error";
  } catch (const BadInput& e) {
    EXPECT_EQ(std::string(e.what()), "--frames A:B: A = 11 is not a frame of this run (11 frames at 5 fps: 0..10)");
  }
  j.first_frame = 5;
  j.end_frame = 5;
  try {
    RunRenderJob(j);
    ADD_FAILURE() << "expected an empty-range error";
  } catch (const BadInput& e) {
    EXPECT_EQ(std::string(e.what()), "--frames A:B: need A < B, got 5:5");
  }
  EXPECT_FALSE(fs::exists(dir / "out" / "frames")) << "nothing is written for a bad range";
  j.end_frame.reset();
  j.video = true;
  // --video without ffmpeg on PATH.
  j.first_frame.reset();
  const std::string old_path = std::getenv("PATH");
  setenv("PATH", "/nonexistent", 1);
  try {
    RunRenderJob(j);
    ADD_FAILURE() << "expected a missing-ffmpeg error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("ffmpeg"), std::string::npos) << e.what();
  }
  setenv("PATH", old_path.c_str(), 1);
}

std::string FileBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// --resume, as after a pre-empted task: complete frames are kept (the same
// file, not rewritten), and a missing frame, a torn one, one of another size
// and a non-PNG are rendered again, to the bytes of an uninterrupted render.
TEST(RenderJob, ResumeKeepsCompleteFramesAndRendersTheRest) {
  const test::TempDir dir("resume");
  RenderJob j = SmallJob(dir);
  j.views = {View::kInertial};
  j.stills = false;
  ASSERT_EQ(RunRenderJob(j).frames, 11);
  const fs::path frames = j.out_dir / "frames" / "inertial";
  auto frame = [&](int k) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06d.png", k);
    return frames / name;
  };
  std::vector<std::string> want;
  for (int k = 0; k < 11; ++k) want.push_back(FileBytes(frame(k)));
  fs::remove(frame(2));                                   // never written
  fs::resize_file(frame(5), fs::file_size(frame(5)) / 2);  // torn
  std::ofstream(frame(7), std::ios::trunc) << "not a png";
  {
    RenderJob other = j;  // a PNG of another size
    other.options.width = 80;
    other.options.height = 48;
    other.out_dir = dir / "other";
    other.first_frame = 9;
    other.end_frame = 10;
    RunRenderJob(other);
    fs::copy_file(dir / "other" / "frames" / "inertial" / "frame_000009.png", frame(9), fs::copy_options::overwrite_existing);
  }
  struct stat before {};
  ASSERT_EQ(stat(frame(3).c_str(), &before), 0);
  j.resume = true;
  const RenderReport r = RunRenderJob(j);
  EXPECT_EQ(r.frames, 4);  // 2, 5, 7 and 9
  EXPECT_EQ(r.kept, 7);
  for (int k = 0; k < 11; ++k) EXPECT_TRUE(FileBytes(frame(k)) == want[k]) << "frame " << k;
  struct stat after {};
  ASSERT_EQ(stat(frame(3).c_str(), &after), 0);
  EXPECT_EQ(after.st_ino, before.st_ino) << "a kept frame is not written again";
  // Without --resume every frame is drawn again.
  j.resume = false;
  EXPECT_EQ(RunRenderJob(j).frames, 11);
  // A FIFO in place of a frame is bad input (BadInput: exit 2), not a
  // failure to write (exit 1), and stays a FIFO.
  fs::remove(frame(4));
  ASSERT_EQ(::mkfifo(frame(4).c_str(), 0600), 0);
  j.resume = true;
  try {
    RunRenderJob(j);
    ADD_FAILURE() << "a FIFO frame was accepted";
  } catch (const BadInput& e) {
    EXPECT_NE(std::string(e.what()).find(frame(4).string()), std::string::npos) << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not BadInput: " << e.what();
  }
  EXPECT_TRUE(fs::is_fifo(frame(4)));
}

TEST(RenderJob, EncodesAnH264Video) {
  const test::TempDir dir("video");
  RenderJob j = SmallJob(dir);
  j.views = {View::kRelative};
  j.stills = false;
  j.video = true;
  const RenderReport r = RunRenderJob(j);
  ASSERT_EQ(r.videos.size(), 1u);
  EXPECT_GT(fs::file_size(r.videos[0]), 1000u);
}

int CountFrameFiles(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().filename().string().rfind("frame_", 0) == 0;
  return n;
}

// Frames in the video as ffprobe decodes them (an independent reader).
int VideoFrames(const fs::path& mp4) {
  const test::ExecResult r = test::Exec({"ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0",
                                         "-show_entries", "stream=nb_read_frames", "-of", "csv=p=0", mp4.string()},
                                        {}, mp4.parent_path());
  EXPECT_EQ(r.status, 0) << r.err;
  return std::atoi(r.out.c_str());
}

TEST(RenderJob, FramesAreBitIdenticalForAnyThreadCountAndBothBackends) {
  const test::TempDir dir("threads");
  RenderJob j = SmallJob(dir);
  j.stills = false;
  struct Config {
    int render_threads, encoder_threads;
    Backend backend;
  };
  // One drawing thread: two or more crash inside Mesa 22.3's llvmpipe
  // (docs/rendering.md, "Speed"); the encoder threads and the backend vary.
  const Config configs[] = {{1, 1, Backend::kOsmesa}, {1, 3, Backend::kOsmesa}, {1, 2, Backend::kEgl}};
  for (int c = 0; c < 3; ++c) {
    j.render_threads = configs[c].render_threads;
    j.encoder_threads = configs[c].encoder_threads;
    j.backend = configs[c].backend;
    j.out_dir = dir / ("out" + std::to_string(c));
    const RenderReport r = RunRenderJob(j);
    EXPECT_EQ(r.frames, 22);
    EXPECT_EQ(r.backend, configs[c].backend);
  }
  int compared = 0;
  for (const char* v : {"inertial", "relative"}) {
    for (const auto& e : fs::directory_iterator(dir / "out0" / "frames" / v)) {
      const std::string a = FileBytes(e.path());
      for (int c = 1; c < 3; ++c) {
        EXPECT_EQ(a, FileBytes(dir / ("out" + std::to_string(c)) / "frames" / v / e.path().filename())) << e.path();
      }
      ++compared;
    }
  }
  EXPECT_EQ(compared, 22);
}

TEST(RenderJob, AVideoEncodesOnlyThisRendersFrames) {
  // 2 s at 10 fps leaves frames 0..20; the same run again at 5 fps with
  // --video must encode its own 11 frames, not 21.
  const test::TempDir dir("stale");
  RenderJob j = SmallJob(dir);
  j.views = {View::kInertial};
  j.stills = false;
  j.fps = 10;
  EXPECT_EQ(RunRenderJob(j).frames, 21);
  j.fps = 5;
  j.video = true;
  const RenderReport r = RunRenderJob(j);
  EXPECT_EQ(r.frames, 11);
  EXPECT_EQ(CountFrameFiles(j.out_dir / "frames" / "inertial"), 11) << "frames 11..20 are not this run's";
  ASSERT_EQ(r.videos.size(), 1u);
  EXPECT_EQ(VideoFrames(r.videos[0]), 11);
}

TEST(RenderJob, ShardsOfAShorterRunIntoAFolderOfALongerOneLeaveOnlyItsFrames) {
  const test::TempDir dir("stale_shards");
  RenderJob j = SmallJob(dir);
  j.views = {View::kInertial};
  j.stills = false;
  j.fps = 10;
  RunRenderJob(j);  // frames 0..20
  j.fps = 5;        // frames 0..10, in two shards
  j.shard_count = 2;
  for (int k = 0; k < 2; ++k) {
    j.shard_index = k;
    EXPECT_EQ(RunRenderJob(j).frames, k == 0 ? 6 : 5);
  }
  EXPECT_EQ(CountFrameFiles(j.out_dir / "frames" / "inertial"), 11);
  // Every frame is this run's: frame 10 shows t = 2 s, as frame 20 at 10 fps did.
  const RgbImage a = ReadPng(j.out_dir / "frames" / "inertial" / "frame_000010.png");
  j.shard_count = 1;
  j.shard_index = 0;
  j.first_frame = 10;
  j.out_dir = dir / "single";
  RunRenderJob(j);
  EXPECT_TRUE(CompareImages(a, ReadPng(j.out_dir / "frames" / "inertial" / "frame_000010.png")).identical);
}

TEST(RenderJob, FfmpegTakesPathsWithQuotesAndBlanksAsTheyAre) {
  // ffmpeg is started without a shell: an output folder with quotes, blanks,
  // $() and a leading dash must be a plain folder name to ffmpeg, and run
  // nothing.
  const test::TempDir dir("shell");
  const RenderJob j = SmallJob(dir / "run");
  const std::string name = "-q'x \"y\" $(touch pwned) `touch pwned2` z%d";
  const test::ExecResult r =
      test::Exec({UAVFORM_EXE, "render", j.run_dir.string(), "--out=" + name, "--video", "--no-stills", "--size", "64x64",
                  "--fps", "5"},
                 {}, dir, dir);
  EXPECT_EQ(r.status, 0) << r.err;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string f = e.path().filename().string();
    EXPECT_TRUE(f != "pwned" && f != "pwned2") << "a shell ran: " << e.path();
  }
  for (const char* v : {"inertial", "relative"}) {
    const fs::path mp4 = dir / name / (std::string(v) + ".mp4");
    EXPECT_TRUE(fs::exists(mp4)) << mp4;
    if (fs::exists(mp4)) {
      EXPECT_EQ(VideoFrames(mp4), 11);
    }
  }
}

}  // namespace
}  // namespace uavform::render
