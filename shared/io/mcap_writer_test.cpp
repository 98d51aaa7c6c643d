// The MCAP writer's file read back record by record: magic, header, chunks
// whose message indexes point at their messages, the summary's statistics and
// chunk indexes, the footer's offsets and CRC.
#include "shared/io/mcap_writer.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <map>
#include <string>
#include <vector>

namespace cartomatic::io {
namespace {

struct Reader {
  const std::string& s;
  size_t pos = 0;
  template <typename T>
  T Get() {
    T v = 0;
    for (size_t i = 0; i < sizeof(T); ++i)
      v |= static_cast<T>(static_cast<uint8_t>(s.at(pos + i))) << (8 * i);
    pos += sizeof(T);
    return v;
  }
  std::string String() {
    const uint32_t n = Get<uint32_t>();
    std::string out = s.substr(pos, n);
    pos += n;
    return out;
  }
};

struct Rec {
  uint8_t op;
  size_t offset;  // Of the opcode.
  std::string content;
};

std::vector<Rec> Records(const std::string& bytes, size_t from, size_t to) {
  std::vector<Rec> out;
  Reader r{bytes, from};
  while (r.pos < to) {
    Rec rec{r.Get<uint8_t>(), r.pos - 1, {}};
    const uint64_t n = r.Get<uint64_t>();
    rec.content = bytes.substr(r.pos, n);
    r.pos += n;
    out.push_back(std::move(rec));
  }
  return out;
}

uint32_t Crc(std::string_view b) {
  return static_cast<uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(b.data()), b.size()));
}

std::string Write(McapWriterOptions options, int messages) {
  McapWriter writer(options);
  auto schema = writer.AddSchema("foxglove.Log", "jsonschema", R"({"type":"object"})");
  EXPECT_TRUE(schema.ok());
  auto a = writer.AddChannel(*schema, "/a", "json");
  auto b = writer.AddChannel(*schema, "/b", "json", {{"robot", "1"}});
  EXPECT_TRUE(a.ok() && b.ok());
  std::string bytes = writer.TakeBytes();
  for (int i = 0; i < messages; ++i) {
    EXPECT_TRUE(writer
                    .AddMessage(i % 3 == 0 ? *b : *a, 1000 + i, 1000 + i,
                                R"({"message":")" + std::to_string(i) + "\"}")
                    .ok());
    if (i % 50 == 0) bytes += writer.TakeBytes();  // Streaming as a recorder does.
  }
  EXPECT_TRUE(writer.Finish().ok());
  EXPECT_FALSE(writer.AddMessage(*a, 1, 1, "{}").ok());  // Finished.
  EXPECT_EQ(writer.stats().messages, static_cast<uint64_t>(messages));
  return bytes + writer.TakeBytes();
}

TEST(McapWriterTest, ChunksIndexesAndSummaryAreConsistent) {
  McapWriterOptions options;
  options.compression = McapCompression::kNone;
  options.chunk_size = 2000;  // Several chunks.
  const int kMessages = 300;
  const std::string bytes = Write(options, kMessages);
  const std::string magic("\x89MCAP0\r\n", 8);
  ASSERT_EQ(bytes.substr(0, 8), magic);
  ASSERT_EQ(bytes.substr(bytes.size() - 8), magic);

  // Footer: the last record before the closing magic.
  Reader footer{bytes, bytes.size() - 8 - 29};
  ASSERT_EQ(footer.Get<uint8_t>(), 0x02);
  ASSERT_EQ(footer.Get<uint64_t>(), 20u);
  const uint64_t summary_start = footer.Get<uint64_t>();
  const uint64_t summary_offset_start = footer.Get<uint64_t>();
  const uint32_t summary_crc = footer.Get<uint32_t>();
  EXPECT_EQ(summary_crc, Crc(std::string_view(bytes).substr(summary_start,
                                                            bytes.size() - 8 - 4 - summary_start)));

  // Data section: messages found through each chunk's message indexes.
  const std::vector<Rec> data = Records(bytes, 8, summary_start);
  ASSERT_EQ(data.front().op, 0x01);
  ASSERT_EQ(data.back().op, 0x0F);
  std::map<size_t, const Rec*> at;
  for (const Rec& r : data) at[r.offset] = &r;
  int found = 0;
  int chunks = 0;
  for (size_t i = 0; i < data.size(); ++i) {
    if (data[i].op != 0x06) continue;
    ++chunks;
    Reader c{data[i].content};
    c.Get<uint64_t>();
    c.Get<uint64_t>();
    const uint64_t size = c.Get<uint64_t>();
    const uint32_t crc = c.Get<uint32_t>();
    EXPECT_EQ(c.String(), "");
    const uint64_t n = c.Get<uint64_t>();
    const std::string records = data[i].content.substr(c.pos, n);
    ASSERT_EQ(records.size(), size);
    EXPECT_EQ(crc, Crc(records));
    for (size_t j = i + 1; j < data.size() && data[j].op == 0x07; ++j) {
      Reader m{data[j].content};
      const uint16_t channel = m.Get<uint16_t>();
      const uint32_t len = m.Get<uint32_t>();
      for (uint32_t k = 0; k < len / 16; ++k) {
        const uint64_t time = m.Get<uint64_t>();
        const uint64_t offset = m.Get<uint64_t>();
        Reader msg{records, offset};
        ASSERT_EQ(msg.Get<uint8_t>(), 0x05);
        msg.Get<uint64_t>();
        EXPECT_EQ(msg.Get<uint16_t>(), channel);
        msg.Get<uint32_t>();
        EXPECT_EQ(msg.Get<uint64_t>(), time);
        ++found;
      }
    }
  }
  EXPECT_EQ(found, kMessages);
  EXPECT_GT(chunks, 2);

  // Summary: statistics and one chunk index per chunk, pointing at chunks.
  const std::vector<Rec> summary = Records(bytes, summary_start, summary_offset_start);
  int indexes = 0;
  for (const Rec& r : summary) {
    Reader s{r.content};
    if (r.op == 0x0B) {
      EXPECT_EQ(s.Get<uint64_t>(), static_cast<uint64_t>(kMessages));
      EXPECT_EQ(s.Get<uint16_t>(), 1);
      EXPECT_EQ(s.Get<uint32_t>(), 2u);
      s.Get<uint32_t>();
      s.Get<uint32_t>();
      EXPECT_EQ(s.Get<uint32_t>(), static_cast<uint32_t>(chunks));
      EXPECT_EQ(s.Get<uint64_t>(), 1000u);
      EXPECT_EQ(s.Get<uint64_t>(), 1000u + kMessages - 1);
    } else if (r.op == 0x08) {
      ++indexes;
      s.Get<uint64_t>();
      s.Get<uint64_t>();
      const uint64_t offset = s.Get<uint64_t>();
      ASSERT_TRUE(at.count(offset));
      EXPECT_EQ(at[offset]->op, 0x06);
    }
  }
  EXPECT_EQ(indexes, chunks);
  // Summary offsets name the groups.
  for (const Rec& r : Records(bytes, summary_offset_start, bytes.size() - 8 - 29)) {
    ASSERT_EQ(r.op, 0x0E);
    Reader s{r.content};
    const uint8_t group = s.Get<uint8_t>();
    const uint64_t start = s.Get<uint64_t>();
    EXPECT_EQ(static_cast<uint8_t>(bytes[start]), group);
  }
}

TEST(McapWriterTest, ZstdShrinksRepetitiveMessages) {
  if (!McapZstdAvailable()) GTEST_SKIP() << "built without libzstd";
  McapWriterOptions none;
  none.compression = McapCompression::kNone;
  const size_t plain = Write(none, 2000).size();
  const size_t zstd = Write(McapWriterOptions{}, 2000).size();
  EXPECT_LT(zstd * 2, plain) << zstd << " vs " << plain;
}

TEST(McapWriterTest, RefusesUnknownChannelsAndSchemas) {
  McapWriterOptions options;
  options.compression = McapCompression::kNone;
  McapWriter writer(options);
  EXPECT_FALSE(writer.AddChannel(5, "/x", "json").ok());
  const Status s = writer.AddMessage(1, 0, 0, "{}");
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("unknown channel 1"), std::string::npos);
}

}  // namespace
}  // namespace cartomatic::io
