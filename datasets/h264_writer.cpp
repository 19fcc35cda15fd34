#include "datasets/h264_writer.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/dict.h>
#include <libavutil/error.h>
#include <libavutil/frame.h>
#include <libavutil/log.h>
#include <libswscale/swscale.h>
}

#include <cmath>

#include "common/error.h"

namespace alvinn::datasets {

namespace {

std::string av_message(int err) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
  av_strerror(err, buf, sizeof buf);
  return buf;
}

}  // namespace

struct H264Writer::State {
  std::string name;  // the file, for errors
  cv::Size size;
  AVFormatContext* fmt = nullptr;
  AVCodecContext* enc = nullptr;
  AVStream* stream = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  SwsContext* sws = nullptr;
  int64_t pts = 0;
  bool open = false;  // header written, trailer not yet

  ~State() {
    sws_freeContext(sws);
    av_packet_free(&packet);
    av_frame_free(&frame);
    avcodec_free_context(&enc);
    if (fmt) {
      if (fmt->pb) avio_closep(&fmt->pb);
      avformat_free_context(fmt);
    }
  }

  [[noreturn]] void fail(const std::string& what, int err) const {
    throw Error(name, "FFmpeg: " + what + (err < 0 ? ": " + av_message(err) : std::string()));
  }

  // Sends `f` (null = flush) and writes every packet the encoder has ready.
  void send(const AVFrame* f) {
    int err = avcodec_send_frame(enc, f);
    if (err < 0) fail("encoding a frame", err);
    for (;;) {
      err = avcodec_receive_packet(enc, packet);
      if (err == AVERROR(EAGAIN) || err == AVERROR_EOF) return;
      if (err < 0) fail("encoding a frame", err);
      av_packet_rescale_ts(packet, enc->time_base, stream->time_base);
      packet->stream_index = stream->index;
      err = av_interleaved_write_frame(fmt, packet);  // takes the packet's reference
      if (err < 0) fail("writing a packet", err);
    }
  }
};

H264Writer::H264Writer(const std::filesystem::path& path, cv::Size size, double fps,
                       const H264Settings& settings)
    : s_(std::make_unique<State>()) {
  State& s = *s_;
  s.name = path.string();
  s.size = size;
  if (size.width <= 0 || size.height <= 0 || size.width % 2 || size.height % 2)
    throw Error(s.name, "H.264 needs an even, positive frame size");
  if (!(fps > 0) || !std::isfinite(fps)) throw Error(s.name, "frame rate must be positive");
  if (settings.crf < 0 || settings.crf > 51) throw Error(s.name, "crf must lie in 0..51");

  // x264's per-file statistics are FFmpeg "info" messages: keep stderr for warnings.
  if (av_log_get_level() > AV_LOG_WARNING) av_log_set_level(AV_LOG_WARNING);
  int err = avformat_alloc_output_context2(&s.fmt, nullptr, nullptr, s.name.c_str());
  if (err < 0 || !s.fmt) s.fail("no container for this file name extension", err);
  const AVCodec* codec = avcodec_find_encoder_by_name("libx264");
  if (!codec) throw Error(s.name, "FFmpeg has no libx264 encoder");
  s.stream = avformat_new_stream(s.fmt, nullptr);
  s.enc = avcodec_alloc_context3(codec);
  if (!s.stream || !s.enc) throw Error(s.name, "FFmpeg: out of memory");
  s.enc->width = size.width;
  s.enc->height = size.height;
  s.enc->pix_fmt = AV_PIX_FMT_YUV420P;
  s.enc->framerate = av_d2q(fps, 1000000);
  s.enc->time_base = av_inv_q(s.enc->framerate);
  s.enc->thread_count = 0;  // x264's own choice (1.5 x cores, frame threads)
  if (s.fmt->oformat->flags & AVFMT_GLOBALHEADER) s.enc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  AVDictionary* opts = nullptr;
  av_dict_set(&opts, "preset", settings.preset.c_str(), 0);
  av_dict_set(&opts, "crf", std::to_string(settings.crf).c_str(), 0);
  err = avcodec_open2(s.enc, codec, &opts);
  av_dict_free(&opts);
  if (err < 0) s.fail("cannot open libx264 with preset '" + settings.preset + "'", err);
  s.stream->time_base = s.enc->time_base;
  s.stream->avg_frame_rate = s.enc->framerate;
  err = avcodec_parameters_from_context(s.stream->codecpar, s.enc);
  if (err < 0) s.fail("stream parameters", err);

  err = avio_open(&s.fmt->pb, s.name.c_str(), AVIO_FLAG_WRITE);
  if (err < 0) s.fail("cannot open the file for writing", err);
  err = avformat_write_header(s.fmt, nullptr);
  if (err < 0) s.fail("writing the header", err);
  s.open = true;

  s.frame = av_frame_alloc();
  s.packet = av_packet_alloc();
  if (!s.frame || !s.packet) throw Error(s.name, "FFmpeg: out of memory");
  s.frame->format = AV_PIX_FMT_YUV420P;
  s.frame->width = size.width;
  s.frame->height = size.height;
  err = av_frame_get_buffer(s.frame, 0);
  if (err < 0) s.fail("frame buffer", err);
  // The same conversion OpenCV's FFmpeg writer uses (swscale, bicubic chroma filter).
  s.sws = sws_getContext(size.width, size.height, AV_PIX_FMT_BGR24, size.width, size.height,
                         AV_PIX_FMT_YUV420P, SWS_BICUBIC, nullptr, nullptr, nullptr);
  if (!s.sws) throw Error(s.name, "FFmpeg: no BGR24 to yuv420p conversion");
}

H264Writer::~H264Writer() = default;

void H264Writer::write(const cv::Mat& bgr) {
  State& s = *s_;
  if (!s.open) throw Error(s.name, "write after close");
  if (bgr.type() != CV_8UC3 || bgr.size() != s.size)
    throw Error(s.name, "frame is not " + std::to_string(s.size.width) + "x" +
                            std::to_string(s.size.height) + " BGR");
  // The encoder may still hold the previous picture (frame threads): give it a new one.
  int err = av_frame_make_writable(s.frame);
  if (err < 0) s.fail("frame buffer", err);
  const uint8_t* src[1] = {bgr.data};
  const int stride[1] = {int(bgr.step)};
  sws_scale(s.sws, src, stride, 0, s.size.height, s.frame->data, s.frame->linesize);
  s.frame->pts = s.pts++;
  s.send(s.frame);
}

void H264Writer::close() {
  State& s = *s_;
  if (!s.open) return;
  s.send(nullptr);
  s.open = false;
  const int err = av_write_trailer(s.fmt);
  if (err < 0) s.fail("writing the trailer", err);
  const int closed = avio_closep(&s.fmt->pb);
  if (closed < 0) s.fail("closing the file", closed);
}

}  // namespace alvinn::datasets
