// Movies through libavcodec, libavformat, libswscale and libavfilter (the GIF's palette), into an AtomicFile.
#include "tracer/output/movie.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <list>
#include <memory>
#include <mutex>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavfilter/avfilter.h>
#include <libavfilter/buffersink.h>
#include <libavfilter/buffersrc.h>
#include <libavformat/avformat.h>
#include <libavformat/avio.h>
#include <libavutil/error.h>
#include <libavutil/log.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>
}

#include "tracer/kernel/memory_size.h"
#include "tracer/output/atomic_file.h"
#include "tracer/output/display_frame.h"

namespace tracer {
namespace {

// ---- the formats -------------------------------------------------------------

enum class MovieKind { kMp4, kWebm, kGif };

struct MovieFormat {
  const char* extension;
  MovieKind kind;
  const char* muxer;    // libavformat's name
  const char* encoder;  // libavcodec's name
};

constexpr MovieFormat kMovieFormats[] = {
    {".mp4", MovieKind::kMp4, "mp4", "libx264"},
    {".webm", MovieKind::kWebm, "webm", "libvpx-vp9"},
    {".gif", MovieKind::kGif, "gif", "gif"},
};

const MovieFormat* movie_format(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  for (const MovieFormat& f : kMovieFormats)
    if (ext == f.extension) return &f;
  return nullptr;
}

// ---- FFmpeg's messages ---------------------------------------------------------

// libav* report the detail of a failure through av_log, the return code
// only its kind: the last error logged is kept for the message, and
// nothing is printed (x264's statistics, libvpx's notes).
std::mutex log_mutex;
std::string last_log_error;
bool log_line_done = true;

void keep_errors(void*, int level, const char* fmt, va_list args) {
  if (level > AV_LOG_ERROR) return;
  char text[512];
  std::vsnprintf(text, sizeof text, fmt, args);
  std::lock_guard<std::mutex> lock(log_mutex);
  if (log_line_done) last_log_error.clear();
  last_log_error += text;
  log_line_done = !last_log_error.empty() && last_log_error.back() == '\n';
}

void quiet_ffmpeg() {
  static std::once_flag once;
  std::call_once(once, [] { av_log_set_callback(keep_errors); });
  std::lock_guard<std::mutex> lock(log_mutex);
  last_log_error.clear();
  log_line_done = true;
}

// What `code` means, with the last error FFmpeg logged, on one line.
std::string av_error(int code) {
  char text[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, text, sizeof text);
  std::string why = text;
  std::lock_guard<std::mutex> lock(log_mutex);
  std::string logged = last_log_error;
  for (char& c : logged)
    if (c == '\n' || c == '\r') c = ' ';
  while (!logged.empty() && logged.back() == ' ') logged.pop_back();
  if (!logged.empty()) why += " (" + logged + ")";
  return why;
}

// ---- owners of FFmpeg's objects ------------------------------------------------

struct FreeFormat {
  void operator()(AVFormatContext* c) const { avformat_free_context(c); }
};
struct FreeCodec {
  void operator()(AVCodecContext* c) const { avcodec_free_context(&c); }
};
struct FreeFrame {
  void operator()(AVFrame* f) const { av_frame_free(&f); }
};
struct FreePacket {
  void operator()(AVPacket* p) const { av_packet_free(&p); }
};
struct FreeSws {
  void operator()(SwsContext* c) const { sws_freeContext(c); }
};
struct FreeGraph {
  void operator()(AVFilterGraph* g) const { avfilter_graph_free(&g); }
};
struct FreeIo {
  void operator()(AVIOContext* pb) const {
    av_freep(&pb->buffer);
    avio_context_free(&pb);
  }
};
// Options handed to libavcodec or libavformat, which take out those they use.
struct Options {
  Options() = default;
  Options(const Options&) = delete;
  Options& operator=(const Options&) = delete;
  ~Options() { av_dict_free(&dict); }
  void set(const char* key, const char* value) { av_dict_set(&dict, key, value, 0); }
  AVDictionary* dict = nullptr;
};
using FramePtr = std::unique_ptr<AVFrame, FreeFrame>;
using IoPtr = std::unique_ptr<AVIOContext, FreeIo>;

// ---- libavformat's output, through an AtomicFile ---------------------------------

// A position in the AtomicFile: the muxer's writing one, and the reading
// one MP4's index move (+faststart) opens beside it.
struct FileCursor {
  AtomicFile* file = nullptr;
  int64_t pos = 0;
};

int write_bytes(void* opaque, uint8_t* data, int size) {
  auto* c = static_cast<FileCursor*>(opaque);
  if (!c->file->write_at(data, size_t(size), c->pos)) return AVERROR(EIO);
  c->pos += size;
  return size;
}

int read_bytes(void* opaque, uint8_t* data, int size) {
  auto* c = static_cast<FileCursor*>(opaque);
  const size_t n = c->file->read_at(data, size_t(size), c->pos);
  if (n == 0) return AVERROR_EOF;
  c->pos += int64_t(n);
  return int(n);
}

int64_t seek_bytes(void* opaque, int64_t offset, int whence) {
  auto* c = static_cast<FileCursor*>(opaque);
  switch (whence & ~AVSEEK_FORCE) {
    case AVSEEK_SIZE: return c->file->size();
    case SEEK_SET: c->pos = offset; break;
    case SEEK_CUR: c->pos += offset; break;
    case SEEK_END: c->pos = c->file->size() + offset; break;
    default: return AVERROR(EINVAL);
  }
  return c->pos;
}

IoPtr make_io(FileCursor& cursor, bool write) {
  constexpr int kBufferBytes = 1 << 16;
  auto* buffer = static_cast<unsigned char*>(av_malloc(kBufferBytes));
  if (!buffer) return nullptr;
  AVIOContext* pb = avio_alloc_context(buffer, kBufferBytes, write ? 1 : 0, &cursor, write ? nullptr : read_bytes,
                                       write ? write_bytes : nullptr, seek_bytes);
  if (!pb) av_free(buffer);
  return IoPtr(pb);
}

// The movie's file: the AtomicFile, the muxer's cursor on it and any
// reading ones the muxer opened (libavformat's io_open, with this as the
// format context's opaque).
struct MovieFile {
  explicit MovieFile(const std::string& path) : file(path) {}
  AtomicFile file;
  FileCursor writer{&file, 0};
  std::list<FileCursor> readers;
};

int open_reader(AVFormatContext* s, AVIOContext** pb, const char*, int flags, AVDictionary**) {
  auto* movie = static_cast<MovieFile*>(s->opaque);
  if (flags & AVIO_FLAG_WRITE) return AVERROR(EPERM);  // one file only
  movie->readers.push_back({&movie->file, 0});
  *pb = make_io(movie->readers.back(), false).release();
  return *pb ? 0 : AVERROR(ENOMEM);
}

int close_reader(AVFormatContext*, AVIOContext* pb) {
  if (pb) FreeIo{}(pb);
  return 0;
}

// ---- the frames' pixels ----------------------------------------------------------

// Frame `path` as 8-bit straight RGBA, display-encoded, `width` × `height`
// (its own size, or one more column or row repeating its last), through
// display_pixel; with `over_black` composited over black and opaque.
std::string display_rgba(const std::string& path, const FrameHeader& first, const DisplayTransform& transform,
                         int width, int height, bool over_black, std::vector<uint8_t>& out) {
  FrameRgba frame;
  if (std::string why = read_frame_rgba(path, frame); !why.empty()) return why;
  const int w = frame.header.width, h = frame.header.height;
  if (w != first.width || h != first.height)
    return path + ": expected a frame of " + std::to_string(first.width) + "x" + std::to_string(first.height) +
           " as the first, found " + std::to_string(w) + "x" + std::to_string(h);
  out.resize(size_t(width) * size_t(height) * 4);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const float* p = &frame.rgba[(size_t(std::min(y, h - 1)) * size_t(w) + size_t(std::min(x, w - 1))) * 4];
      float shown[4];
      display_pixel(p, frame.header.linear, transform, shown);
      uint8_t* q = &out[(size_t(y) * size_t(width) + size_t(x)) * 4];
      const float cover = over_black ? shown[3] : 1.0f;
      for (int c = 0; c < 3; ++c) q[c] = uint8_t(std::lround(shown[c] * cover * 255.0f));
      q[3] = over_black ? 255 : uint8_t(std::lround(shown[3] * 255.0f));
    }
  }
  return {};
}

// An AVFrame of `format` and size, its buffers allocated.
FramePtr make_frame(AVPixelFormat format, int width, int height, std::string& why) {
  FramePtr f(av_frame_alloc());
  if (!f) {
    why = "out of memory";
    return nullptr;
  }
  f->format = format;
  f->width = width;
  f->height = height;
  if (const int err = av_frame_get_buffer(f.get(), 0); err < 0) {
    why = av_error(err);
    return nullptr;
  }
  return f;
}

// ---- the encoder and the muxer -----------------------------------------------------

// One movie being encoded into a MovieFile.
class MovieEncoder {
 public:
  MovieEncoder(MovieFile& file, const MovieFormat& format) : file_(file), format_(format) {}
  ~MovieEncoder() {
    // Buffers of a muxer that never finished go with it; the file goes
    // with the AtomicFile.
    if (oc_) oc_->pb = nullptr;
  }

  // Opens the encoder and the muxer for frames of `width` × `height` in
  // `pixels` at `rate`, and writes the header. "" or why not.
  std::string open(int width, int height, AVPixelFormat pixels, FrameRate rate) {
    const AVCodec* codec = avcodec_find_encoder_by_name(format_.encoder);
    if (!codec)
      return std::string("this FFmpeg has no ") + format_.encoder + " encoder for " + format_.extension +
             " (Debian's libavcodec59 has it; a build without it cannot write this format)";
    AVFormatContext* oc = nullptr;
    if (const int err = avformat_alloc_output_context2(&oc, nullptr, format_.muxer, file_.file.target().c_str());
        err < 0)
      return "cannot start the " + std::string(format_.muxer) + " muxer: " + av_error(err);
    oc_.reset(oc);
    io_ = make_io(file_.writer, true);
    if (!io_) return "out of memory";
    oc_->pb = io_.get();
    oc_->opaque = &file_;
    oc_->io_open = open_reader;
    oc_->io_close2 = close_reader;

    enc_.reset(avcodec_alloc_context3(codec));
    if (!enc_) return "out of memory";
    enc_->width = width;
    enc_->height = height;
    enc_->pix_fmt = pixels;
    enc_->time_base = AVRational{rate.den, rate.num};
    enc_->framerate = AVRational{rate.num, rate.den};
    enc_->sample_aspect_ratio = AVRational{1, 1};
    if (oc_->oformat->flags & AVFMT_GLOBALHEADER) enc_->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    if (format_.kind != MovieKind::kGif) {
      // The frames are sRGB: BT.709 primaries, its matrix in limited range
      // (libswscale converts with it), the sRGB curve.
      enc_->color_primaries = AVCOL_PRI_BT709;
      enc_->colorspace = AVCOL_SPC_BT709;
      enc_->color_trc = AVCOL_TRC_IEC61966_2_1;
      enc_->color_range = AVCOL_RANGE_MPEG;
    }
    Options codec_options;
    if (format_.kind == MovieKind::kMp4) {
      codec_options.set("crf", "18");
      codec_options.set("preset", "medium");
      codec_options.set("profile", "high");
    } else if (format_.kind == MovieKind::kWebm) {
      // Constant quality (CRF with no bit rate); "good" at speed 2, with
      // rows in parallel.
      enc_->bit_rate = 0;
      codec_options.set("crf", "30");
      codec_options.set("deadline", "good");
      codec_options.set("cpu-used", "2");
      codec_options.set("row-mt", "1");
    }
    if (const int err = avcodec_open2(enc_.get(), codec, &codec_options.dict); err < 0)
      return "cannot open the " + std::string(format_.encoder) + " encoder: " + av_error(err);
    if (const AVDictionaryEntry* left = av_dict_get(codec_options.dict, "", nullptr, AV_DICT_IGNORE_SUFFIX))
      return std::string("the ") + format_.encoder + " encoder has no option " + left->key;

    stream_ = avformat_new_stream(oc_.get(), nullptr);
    if (!stream_) return "out of memory";
    stream_->time_base = enc_->time_base;
    stream_->avg_frame_rate = enc_->framerate;
    if (const int err = avcodec_parameters_from_context(stream_->codecpar, enc_.get()); err < 0) return av_error(err);
    // MP4: the index before the frames; GIF: loop forever.
    Options muxer_options;
    if (format_.kind == MovieKind::kMp4) muxer_options.set("movflags", "+faststart");
    if (format_.kind == MovieKind::kGif) muxer_options.set("loop", "0");
    if (const int err = avformat_write_header(oc_.get(), &muxer_options.dict); err < 0)
      return "cannot start the movie: " + av_error(err);
    packet_.reset(av_packet_alloc());
    return packet_ ? std::string() : std::string("out of memory");
  }

  // Encodes `frame` (its pts set here, in frames) and writes what the
  // encoder gives back.
  std::string add(AVFrame* frame) {
    frame->pts = next_pts_++;
    return send(frame);
  }

  // Drains the encoder, writes the trailer and flushes the file.
  std::string finish() {
    if (std::string why = send(nullptr); !why.empty()) return why;
    if (const int err = av_write_trailer(oc_.get()); err < 0) return "cannot finish the movie: " + av_error(err);
    avio_flush(oc_->pb);
    if (oc_->pb->error < 0) return "cannot write the movie: " + av_error(oc_->pb->error);
    return {};
  }

 private:
  std::string send(AVFrame* frame) {
    if (const int err = avcodec_send_frame(enc_.get(), frame); err < 0)
      return "cannot encode frame " + std::to_string(next_pts_ - 1) + ": " + av_error(err);
    for (;;) {
      const int got = avcodec_receive_packet(enc_.get(), packet_.get());
      if (got == AVERROR(EAGAIN) || got == AVERROR_EOF) return {};
      if (got < 0) return "cannot encode: " + av_error(got);
      // Every frame lasts one frame: the last one's duration is the
      // movie's end (MP4's and WebM's frame rate, GIF's last delay).
      if (packet_->duration <= 0) packet_->duration = 1;
      av_packet_rescale_ts(packet_.get(), enc_->time_base, stream_->time_base);
      packet_->stream_index = stream_->index;
      if (const int err = av_interleaved_write_frame(oc_.get(), packet_.get()); err < 0)
        return "cannot write the movie: " + av_error(err);
      if (!file_.file.ok()) return file_.file.error();
    }
  }

  MovieFile& file_;
  const MovieFormat& format_;
  IoPtr io_;
  std::unique_ptr<AVFormatContext, FreeFormat> oc_;
  std::unique_ptr<AVCodecContext, FreeCodec> enc_;
  std::unique_ptr<AVPacket, FreePacket> packet_;
  AVStream* stream_ = nullptr;
  int64_t next_pts_ = 0;
};

// ---- the formats' frame loops ---------------------------------------------------

struct MovieJob {
  const std::vector<std::string>& frames;
  const MovieOptions& options;
  FrameHeader first = {};     // the first frame's size
  bool alpha = false;         // any frame has alpha
  int width = 0, height = 0;  // the movie's
  FrameRate rate = {};

  bool cancelled() const { return options.cancel && *options.cancel; }
  DisplayTransform transform() const { return {options.exposure, options.tone}; }
};

constexpr const char* kInterrupted = "interrupted before the movie was complete";

// MP4 and WebM: each frame converted to YUV (BT.709, limited range) by
// libswscale and encoded.
std::string encode_yuv(const MovieJob& job, MovieEncoder& encoder, MovieKind kind) {
  const bool with_alpha = kind == MovieKind::kWebm && job.alpha;
  const AVPixelFormat yuv = with_alpha ? AV_PIX_FMT_YUVA420P : AV_PIX_FMT_YUV420P;
  if (std::string why = encoder.open(job.width, job.height, yuv, job.rate); !why.empty()) return why;
  std::unique_ptr<SwsContext, FreeSws> sws(sws_getContext(job.width, job.height, AV_PIX_FMT_RGBA, job.width,
                                                          job.height, yuv,
                                                          SWS_BICUBIC | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INP,
                                                          nullptr, nullptr, nullptr));
  if (!sws) return "cannot convert RGBA to " + std::string(av_get_pix_fmt_name(yuv));
  const int* bt709 = sws_getCoefficients(SWS_CS_ITU709);
  sws_setColorspaceDetails(sws.get(), bt709, 1, bt709, 0, 0, 1 << 16, 1 << 16);
  std::vector<uint8_t> rgba;
  std::string why;
  for (const std::string& path : job.frames) {
    if (job.cancelled()) return kInterrupted;
    if (why = display_rgba(path, job.first, job.transform(), job.width, job.height, !with_alpha, rgba); !why.empty())
      return why;
    // A fresh frame each time: the encoder may keep a reference to the last.
    FramePtr frame = make_frame(yuv, job.width, job.height, why);
    if (!frame) return why;
    const uint8_t* src[1] = {rgba.data()};
    const int stride[1] = {job.width * 4};
    sws_scale(sws.get(), src, stride, 0, job.height, frame->data, frame->linesize);
    if (why = encoder.add(frame.get()); !why.empty()) return why;
  }
  return encoder.finish();
}

// A filter of `graph`: "" or why not.
std::string add_filter(AVFilterGraph* graph, const char* filter, const char* name, const std::string& args,
                       AVFilterContext*& out) {
  const int err = avfilter_graph_create_filter(&out, avfilter_get_by_name(filter), name,
                                               args.empty() ? nullptr : args.c_str(), nullptr, graph);
  return err < 0 ? std::string("cannot set up the ") + filter + " filter: " + av_error(err) : std::string();
}

// A BGRA frame (palettegen's and paletteuse's input) of one movie frame.
std::string bgra_frame(const MovieJob& job, const std::string& path, std::vector<uint8_t>& rgba, FramePtr& out) {
  if (std::string why = display_rgba(path, job.first, job.transform(), job.width, job.height, !job.alpha, rgba);
      !why.empty())
    return why;
  std::string why;
  out = make_frame(AV_PIX_FMT_BGRA, job.width, job.height, why);
  if (!out) return why;
  for (int y = 0; y < job.height; ++y) {
    const uint8_t* s = &rgba[size_t(y) * size_t(job.width) * 4];
    uint8_t* d = out->data[0] + ptrdiff_t(y) * out->linesize[0];
    for (int x = 0; x < job.width; ++x, s += 4, d += 4) {
      d[0] = s[2];
      d[1] = s[1];
      d[2] = s[0];
      d[3] = s[3];
    }
  }
  return {};
}

// Pushes `frame` (null: the end) into `source` and hands every frame
// `sink` gives back to `take`.
template <typename Take>
std::string filter_frame(AVFilterContext* source, AVFilterContext* sink, AVFrame* frame, Take take) {
  if (const int err = av_buffersrc_add_frame_flags(source, frame, AV_BUFFERSRC_FLAG_KEEP_REF | AV_BUFFERSRC_FLAG_PUSH);
      err < 0)
    return "cannot filter a frame: " + av_error(err);
  for (;;) {
    FramePtr got(av_frame_alloc());
    if (!got) return "out of memory";
    const int err = av_buffersink_get_frame(sink, got.get());
    if (err == AVERROR(EAGAIN) || err == AVERROR_EOF) return {};
    if (err < 0) return "cannot filter a frame: " + av_error(err);
    if (std::string why = take(got); !why.empty()) return why;
  }
}

// GIF: one palette from every frame (palettegen over all of them, one at a
// time), then each frame mapped to it (paletteuse) and encoded.
std::string encode_gif(const MovieJob& job, MovieEncoder& encoder) {
  const std::string size = std::to_string(job.width) + "x" + std::to_string(job.height);
  const std::string source_args = "video_size=" + size + ":pix_fmt=bgra:time_base=" + std::to_string(job.rate.den) +
                                  "/" + std::to_string(job.rate.num) + ":pixel_aspect=1/1";
  std::vector<uint8_t> rgba;
  std::string why;
  // Every frame through the graph from `source` to `sink`, then its end;
  // `take` gets what comes out. Both passes read the frames again, so only
  // one is in memory.
  auto filter_every_frame = [&](AVFilterContext* source, AVFilterContext* sink, auto&& take) -> std::string {
    int64_t pts = 0;
    for (const std::string& path : job.frames) {
      if (job.cancelled()) return kInterrupted;
      FramePtr frame;
      if (std::string err = bgra_frame(job, path, rgba, frame); !err.empty()) return err;
      frame->pts = pts++;
      if (std::string err = filter_frame(source, sink, frame.get(), take); !err.empty()) return err;
    }
    return filter_frame(source, sink, nullptr, take);
  };
  FramePtr palette;
  {
    std::unique_ptr<AVFilterGraph, FreeGraph> graph(avfilter_graph_alloc());
    if (!graph) return "out of memory";
    AVFilterContext *source = nullptr, *gen = nullptr, *sink = nullptr;
    if (!(why = add_filter(graph.get(), "buffer", "frames", source_args, source)).empty()) return why;
    const std::string gen_args =
        std::string("max_colors=256:stats_mode=full:reserve_transparent=") + (job.alpha ? "1" : "0");
    if (!(why = add_filter(graph.get(), "palettegen", "palette", gen_args, gen)).empty()) return why;
    if (!(why = add_filter(graph.get(), "buffersink", "out", "", sink)).empty()) return why;
    if (avfilter_link(source, 0, gen, 0) < 0 || avfilter_link(gen, 0, sink, 0) < 0)
      return "cannot link the palette filters";
    if (const int err = avfilter_graph_config(graph.get(), nullptr); err < 0)
      return "cannot set up the palette filters: " + av_error(err);
    auto keep = [&palette](FramePtr& f) {
      palette = std::move(f);
      return std::string();
    };
    if (!(why = filter_every_frame(source, sink, keep)).empty()) return why;
    if (!palette) return "libavfilter's palettegen gave no palette";
  }

  if (std::string err = encoder.open(job.width, job.height, AV_PIX_FMT_PAL8, job.rate); !err.empty()) return err;
  std::unique_ptr<AVFilterGraph, FreeGraph> graph(avfilter_graph_alloc());
  if (!graph) return "out of memory";
  AVFilterContext *source = nullptr, *colours = nullptr, *use = nullptr, *sink = nullptr;
  const std::string palette_args = "video_size=" + std::to_string(palette->width) + "x" +
                                   std::to_string(palette->height) + ":pix_fmt=" +
                                   av_get_pix_fmt_name(AVPixelFormat(palette->format)) + ":time_base=" +
                                   std::to_string(job.rate.den) + "/" + std::to_string(job.rate.num) +
                                   ":pixel_aspect=1/1";
  if (!(why = add_filter(graph.get(), "buffer", "frames", source_args, source)).empty()) return why;
  if (!(why = add_filter(graph.get(), "buffer", "colours", palette_args, colours)).empty()) return why;
  if (!(why = add_filter(graph.get(), "paletteuse", "map", "dither=sierra2_4a:diff_mode=rectangle:alpha_threshold=128",
                         use))
           .empty())
    return why;
  if (!(why = add_filter(graph.get(), "buffersink", "out", "", sink)).empty()) return why;
  if (avfilter_link(source, 0, use, 0) < 0 || avfilter_link(colours, 0, use, 1) < 0 ||
      avfilter_link(use, 0, sink, 0) < 0)
    return "cannot link the palette filters";
  if (const int err = avfilter_graph_config(graph.get(), nullptr); err < 0)
    return "cannot set up the palette filters: " + av_error(err);
  // The palette holds for every frame (paletteuse keeps its last one).
  palette->pts = 0;
  if (const int err = av_buffersrc_add_frame_flags(colours, palette.get(), AV_BUFFERSRC_FLAG_KEEP_REF); err < 0)
    return "cannot filter the palette: " + av_error(err);
  if (const int err = av_buffersrc_add_frame_flags(colours, nullptr, 0); err < 0)
    return "cannot filter the palette: " + av_error(err);
  auto encode = [&encoder](FramePtr& f) { return encoder.add(f.get()); };
  if (!(why = filter_every_frame(source, sink, encode)).empty()) return why;
  return encoder.finish();
}

}  // namespace

FrameRate movie_frame_rate(double fps) {
  if (!(fps > 0) || fps > kMaxMovieFps) return {};
  const double whole = std::round(fps);
  if (std::abs(fps - whole) < 1e-9) return {int(whole), 1};
  const double ntsc = std::round(fps * 1.001);
  if (std::abs(fps - ntsc * 1000 / 1001) < 0.0015) return {int(ntsc) * 1000, 1001};
  // The nearest fraction with a denominator up to 1000.
  FrameRate best{int(whole), 1};
  double best_error = std::abs(fps - whole);
  for (int den = 2; den <= 1000; ++den) {
    const double num = std::round(fps * den);
    if (const double e = std::abs(fps - num / den); e < best_error - 1e-12) {
      best = {int(num), den};
      best_error = e;
    }
  }
  return best;
}

std::string check_movie_path(const std::string& path) {
  if (movie_format(path)) return {};
  return "expected a movie file ending in .mp4 (H.264), .webm (VP9) or .gif, found '" + path + "'";
}

uint64_t movie_bytes(const std::string& path, int width, int height) {
  const uint64_t pixels = uint64_t(std::max(width, 1) + 1) * uint64_t(std::max(height, 1) + 1);
  // What the encoders hold, from peaks measured at 1280x720 (resident
  // memory over that of a movie refused before it starts), rounded up:
  // x264's preset medium keeps its look-ahead of 40 frames and more,
  // libvpx its 25 frames of lag, the GIF path a frame at each filter.
  uint64_t encoder = 64 * pixels;
  if (const MovieFormat* f = movie_format(path)) {
    if (f->kind == MovieKind::kMp4) encoder = 200 * pixels;
    if (f->kind == MovieKind::kWebm) encoder = 180 * pixels;
  }
  return frame_rgba_bytes(width, height) + 4 * pixels + encoder;
}

namespace {

// What can be checked before a frame is encoded, with the job's sizes.
std::string plan_movie(MovieJob& job, const std::string& path) {
  const std::vector<std::string>& frames = job.frames;
  const MovieOptions& options = job.options;
  if (std::string why = check_movie_path(path); !why.empty()) return why;
  if (frames.empty()) return "no frames for the movie " + path;
  if (!(options.fps > 0 && options.fps <= kMaxMovieFps))
    return "the movie " + path + ": expected a frame rate above 0 and at most " +
           std::to_string(int(kMaxMovieFps)) + " fps, found " + std::to_string(options.fps);
  job.rate = movie_frame_rate(options.fps);
  // Every header first: a frame of another size is refused before
  // anything is encoded.
  for (size_t i = 0; i < frames.size(); ++i) {
    FrameHeader header;
    if (std::string why = read_frame_header(frames[i], header); !why.empty()) return why;
    if (i == 0) job.first = header;
    if (header.width != job.first.width || header.height != job.first.height)
      return frames[i] + ": expected a frame of " + std::to_string(job.first.width) + "x" +
             std::to_string(job.first.height) + " as the first (" + frames[0] + "), found " +
             std::to_string(header.width) + "x" + std::to_string(header.height);
    job.alpha = job.alpha || header.has_alpha;
  }
  job.width = job.first.width;
  job.height = job.first.height;
  if (movie_format(path)->kind == MovieKind::kMp4) {
    job.width += job.width % 2;
    job.height += job.height % 2;
  }
  if (const uint64_t need = movie_bytes(path, job.first.width, job.first.height); need > options.max_memory)
    return "the movie " + path + ": " +
           memory_refusal(std::to_string(frames.size()) + " frames of " + std::to_string(job.first.width) + "x" +
                              std::to_string(job.first.height),
                          need, options.max_memory);
  // Renaming over a folder, a device or a link would replace it: only a
  // regular file, or nothing, is replaced.
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::symlink_status(path, ec);
  if (!ec && std::filesystem::exists(st) && !std::filesystem::is_regular_file(st))
    return "'" + path + "' exists and is not a regular file; not replaced";
  return {};
}

}  // namespace

std::string check_movie(const std::vector<std::string>& frames, const std::string& path,
                        const MovieOptions& options) {
  MovieJob job{frames, options};
  return plan_movie(job, path);
}

std::string write_movie(const std::vector<std::string>& frames, const std::string& path,
                        const MovieOptions& options) {
  MovieJob job{frames, options};
  if (std::string why = plan_movie(job, path); !why.empty()) return why;
  const MovieFormat& format = *movie_format(path);
  quiet_ffmpeg();
  MovieFile file(path);
  if (!file.file.ok()) return file.file.error();
  std::string why;
  {
    MovieEncoder encoder(file, format);
    why = format.kind == MovieKind::kGif ? encode_gif(job, encoder) : encode_yuv(job, encoder, format.kind);
  }
  if (!why.empty()) {
    // A write that failed says so itself; other failures name the movie.
    return file.file.ok() ? "cannot write the movie " + path + ": " + why : file.file.error();
  }
  return file.file.commit();
}

}  // namespace tracer
