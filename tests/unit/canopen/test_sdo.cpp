// SDO client against SDO server through the master and a simulated device on the virtual bus.
#include <functional>
#include <optional>
#include <set>

#include "cell.h"
#include "krcell/canopen/co/sdo_error.h"
#include "krcell/canopen/co/sdo_server.h"

namespace krcell::canopen::test {
namespace {

struct Result {
  std::error_code ec;
  std::vector<uint8_t> data;
  bool done = false;
};

SdoCallback into(Result& r) {
  return [&r](std::error_code ec, uint16_t, uint8_t, std::span<const uint8_t> d) {
    r.ec = ec;
    r.data.assign(d.begin(), d.end());
    r.done = true;
  };
}

class Sdo : public ::testing::Test {
 protected:
  void SetUp() override {
    const cia401::Channels ch{8, 8, 2, 2};
    cell.add_device(device(3, ch));
    MasterConfig cfg;
    cfg.sync_period = 0ms;
    cfg.nodes.push_back(cia401_node(3, ch, 255));
    cell.make_master(cfg);
    cell.devices[0]->start();
    cell.master->start();
    ASSERT_TRUE(cell.run_until([&] { return cell.master->node_operational(3); }, 1s));
  }
  Result read(uint16_t idx, uint8_t sub) {
    Result r;
    cell.master->sdo_read(3, idx, sub, into(r));
    EXPECT_TRUE(cell.run_until([&] { return r.done; }, 2s));
    return r;
  }
  Result write(uint16_t idx, uint8_t sub, std::vector<uint8_t> d) {
    Result r;
    cell.master->sdo_write(3, idx, sub, std::move(d), into(r));
    EXPECT_TRUE(cell.run_until([&] { return r.done; }, 2s));
    return r;
  }
  Cell cell;
};

TEST_F(Sdo, ExpeditedReadAndWrite) {
  Result r = read(0x1000, 0);
  ASSERT_FALSE(r.ec) << r.ec.message();
  EXPECT_EQ(r.data, (std::vector<uint8_t>{0x91, 0x01, 0x0F, 0x00}));  // CiA 401, DI DO AI AO
  ASSERT_FALSE(write(0x2000, 0, {0x78, 0x56, 0x34, 0x12}).ec);
  EXPECT_EQ(cell.devices[0]->slave().od().get(0x2000, 0), 0x12345678u);
  r = read(0x2000, 0);
  EXPECT_EQ(r.data, (std::vector<uint8_t>{0x78, 0x56, 0x34, 0x12}));
  r = read(0x1017, 0);  // written by the boot sequence
  EXPECT_EQ(r.data, (std::vector<uint8_t>{50, 0}));
}

TEST_F(Sdo, SegmentedReadAndWrite) {
  Result r = read(0x1008, 0);
  ASSERT_FALSE(r.ec) << r.ec.message();
  EXPECT_EQ(std::string(r.data.begin(), r.data.end()), "krcell CiA 401 simulated I/O module");
  std::vector<uint8_t> blob(200);
  for (std::size_t i = 0; i < blob.size(); ++i) blob[i] = static_cast<uint8_t>(i * 7 + 1);
  ASSERT_FALSE(write(0x2001, 0, blob).ec);
  EXPECT_EQ(cell.devices[0]->slave().od().find(0x2001, 0)->value, blob);
  r = read(0x2001, 0);
  ASSERT_FALSE(r.ec);
  EXPECT_EQ(r.data, blob);
  // Lengths around the segment boundary (7 bytes per segment) and the expedited limit.
  for (std::size_t n : {0u, 5u, 7u, 8u, 14u, 15u}) {
    std::vector<uint8_t> d(n, static_cast<uint8_t>(n));
    ASSERT_FALSE(write(0x2001, 0, d).ec) << n;
    EXPECT_EQ(read(0x2001, 0).data, d) << n;
  }
}

TEST_F(Sdo, AbortsArriveAsErrorCodes) {
  EXPECT_EQ(read(0x3000, 0).ec, SdoErrc::no_object);
  EXPECT_EQ(read(0x1018, 9).ec, SdoErrc::no_subindex);
  EXPECT_EQ(write(0x1018, 1, {1, 2, 3, 4}).ec, SdoErrc::read_only);
  EXPECT_EQ(write(0x2000, 0, {1, 2}).ec, SdoErrc::type_length_low);
  EXPECT_EQ(write(0x1008, 0, std::vector<uint8_t>(20, 'x')).ec, SdoErrc::read_only);
  // The device is still fine afterwards.
  EXPECT_FALSE(read(0x1000, 0).ec);
}

TEST(SdoTimeout, NoAnswerIsTimeoutAndTheClientSendsAnAbort) {
  Cell cell;
  MasterConfig cfg;
  cfg.sync_period = 0ms;
  cfg.sdo_timeout = 100ms;
  NodeConfig n;
  n.id = 9;  // nobody answers for node 9
  cfg.nodes.push_back(n);
  cell.make_master(cfg);
  std::vector<CanFrame> seen;
  cell.bus.set_monitor([&](const CanFrame& f) { seen.push_back(f); });
  Result r;
  cell.master->start();
  cell.master->sdo_read(9, 0x1000, 0, into(r));
  cell.run_for(99ms);
  EXPECT_FALSE(r.done);
  cell.run_for(2ms);
  ASSERT_TRUE(r.done);
  EXPECT_EQ(r.ec, SdoErrc::timeout);
  ASSERT_FALSE(seen.empty());
  const CanFrame& abort = seen.back();
  EXPECT_EQ(abort.cob_id(), 0x609u);
  EXPECT_EQ(abort.data[0], 0x80);
  EXPECT_EQ(abort.data[7], 0x05);
  EXPECT_EQ(abort.data[6], 0x04);
  // An unconfigured node is refused at once.
  Result u;
  cell.master->sdo_read(42, 0x1000, 0, into(u));
  EXPECT_TRUE(u.done);
  EXPECT_EQ(u.ec, SdoErrc::no_sdo);
}

TEST(SdoServer, ToggleErrorAndUnknownCommandAbort) {
  ObjectDictionary od;
  od.add_string(0x1008, 0, Access::ro, "0123456789ABCDEF");
  SdoServer srv(od, 4);
  CanFrame resp;
  ASSERT_TRUE(
      srv.on_request(CanFrame::make(0x604, {0x40, 0x08, 0x10, 0, 0, 0, 0, 0}), TimePoint{0}, resp));
  EXPECT_EQ(resp.data[0], 0x41);  // segmented, size indicated
  EXPECT_EQ(resp.data[4], 16);
  // First segment request must have toggle 0; send toggle 1.
  ASSERT_TRUE(
      srv.on_request(CanFrame::make(0x604, {0x70, 0, 0, 0, 0, 0, 0, 0}), TimePoint{0}, resp));
  EXPECT_EQ(resp.data[0], 0x80);
  EXPECT_EQ(resp.data[4] | (resp.data[5] << 8) | (resp.data[6] << 16) | (resp.data[7] << 24),
            0x05030000);
  // A block upload asking for 0 segments per block is refused (invalid block size).
  ASSERT_TRUE(
      srv.on_request(CanFrame::make(0x604, {0xA0, 0x08, 0x10, 0, 0, 0, 0, 0}), TimePoint{0}, resp));
  EXPECT_EQ(resp.data[0], 0x80);
  EXPECT_EQ(resp.data[7], 0x05);
  EXPECT_EQ(resp.data[4], 0x02);
  // Reserved command specifier 7.
  ASSERT_TRUE(
      srv.on_request(CanFrame::make(0x604, {0xE0, 0x08, 0x10, 0, 0, 0, 0, 0}), TimePoint{0}, resp));
  EXPECT_EQ(resp.data[0], 0x80);
  EXPECT_EQ(resp.data[4], 0x01);
  // Short frames are ignored.
  EXPECT_FALSE(srv.on_request(CanFrame::make(0x604, {0x40, 0x08}), TimePoint{0}, resp));
  // A stalled segmented transfer times out.
  ASSERT_TRUE(
      srv.on_request(CanFrame::make(0x604, {0x40, 0x08, 0x10, 0, 0, 0, 0, 0}), TimePoint{0}, resp));
  EXPECT_FALSE(srv.poll(TimePoint{0} + 999ms, resp));
  ASSERT_TRUE(srv.poll(TimePoint{0} + 1001ms, resp));
  EXPECT_EQ(resp.data[6], 0x04);
}

// ---- block transfer ---------------------------------------------------------------------

TEST(SdoBlock, Crc16IsTheCcittVariantOfCia301) {
  const std::string s = "123456789";
  EXPECT_EQ(sdo_crc16(std::vector<uint8_t>(s.begin(), s.end())), 0x31C3);
  EXPECT_EQ(sdo_crc16({}), 0x0000);
}

TEST_F(Sdo, BlockReadAndWriteThroughTheMaster) {
  std::vector<CanFrame> seen;
  cell.bus.set_monitor([&](const CanFrame& f) { seen.push_back(f); });
  SdoClient* cli = cell.master->sdo_client(3);
  ASSERT_NE(cli, nullptr);
  // Sizes around the segment (7 bytes) and sub-block (32 x 7 bytes) boundaries.
  const std::size_t sizes[] = {0, 1, 6, 7, 8, 100, 223, 224, 225, 1000, 5000};
  uint64_t transfers = 0;
  for (std::size_t n : sizes) {
    std::vector<uint8_t> blob(n);
    for (std::size_t i = 0; i < n; ++i) blob[i] = static_cast<uint8_t>(i * 31 + n);
    Result w;
    cell.master->sdo_write(3, 0x2001, 0, blob, into(w), /*block=*/true);
    ASSERT_TRUE(cell.run_until([&] { return w.done; }, 2s)) << n;
    ASSERT_FALSE(w.ec) << n << ": " << w.ec.message();
    EXPECT_EQ(cell.devices[0]->slave().od().find(0x2001, 0)->value, blob) << n;
    Result r;
    cell.master->sdo_read(3, 0x2001, 0, into(r), /*block=*/true);
    ASSERT_TRUE(cell.run_until([&] { return r.done; }, 2s)) << n;
    ASSERT_FALSE(r.ec) << n << ": " << r.ec.message();
    EXPECT_EQ(r.data, blob) << n;
    transfers += 2;
  }
  EXPECT_EQ(cli->block_stats().transfers, transfers);
  EXPECT_EQ(cli->block_stats().repeated, 0u);
  // The frames were block frames: download initiate 0xC6, upload initiate 0xA4.
  std::size_t dl = 0, ul = 0;
  for (const auto& f : seen) {
    if (f.cob_id() != 0x603) continue;
    dl += f.data[0] == 0xC6 && f.data[1] == 0x01 && f.data[2] == 0x20;
    ul += f.data[0] == 0xA4 && f.data[1] == 0x01 && f.data[2] == 0x20;
  }
  EXPECT_EQ(dl, std::size(sizes));
  EXPECT_EQ(ul, std::size(sizes));
  // Aborts arrive as error codes in block mode too.
  Result e;
  cell.master->sdo_read(3, 0x3000, 0, into(e), true);
  ASSERT_TRUE(cell.run_until([&] { return e.done; }, 2s));
  EXPECT_EQ(e.ec, SdoErrc::no_object);
  cell.master->sdo_write(3, 0x1008, 0, std::vector<uint8_t>(50, 'x'), into(e), true);
  e.done = false;
  ASSERT_TRUE(cell.run_until([&] { return e.done; }, 2s));
  EXPECT_EQ(e.ec, SdoErrc::read_only);
}

// Client and server connected by hand, so that single frames can be dropped, corrupted or
// answered by something else.
struct Collect final : Channel {
  std::vector<CanFrame> frames;
  std::error_code send(const CanFrame& f) noexcept override {
    frames.push_back(f);
    return {};
  }
  bool receive(CanFrame&, std::error_code&) noexcept override { return false; }
  ChannelStats stats() const noexcept override { return {}; }
};

struct Link {
  ObjectDictionary od;
  SdoServer server{od, 4};
  SdoClient client{4, 500ms};
  TxQueue ctx, stx;
  TimePoint now{0};
  // Return false to drop a frame; may modify it.
  std::function<bool(CanFrame&)> to_server = [](CanFrame&) { return true; };
  std::function<bool(CanFrame&)> to_client = [](CanFrame&) { return true; };

  Link() { od.add(0x2001, 0, DataType::domain, Access::rw, 0, false, "blob"); }
  void run(const bool& done) {
    for (int step = 0; step < 10000 && !done; ++step) {
      client.poll(now, ctx);
      Collect c2s, s2c;
      ctx.flush(c2s);
      for (CanFrame& f : c2s.frames) {
        if (!to_server(f)) continue;
        CanFrame r;
        if (server.on_request(f, now, r)) stx.push(r);
        while (server.take_queued(r)) stx.push(r);
      }
      stx.flush(s2c);
      for (CanFrame& f : s2c.frames)
        if (to_client(f)) client.on_response(f, now, ctx);
      CanFrame abort;
      if (server.poll(now, abort)) stx.push(abort);
      now += 1ms;
    }
  }
};

TEST(SdoBlock, LostSegmentsAreRepeatedFromTheLastAcknowledgedOne) {
  Link l;
  std::vector<uint8_t> blob(1000);
  for (std::size_t i = 0; i < blob.size(); ++i) blob[i] = static_cast<uint8_t>(i ^ 0x5A);
  // Download: drop the first transmission of segment 5 of every sub-block.
  std::set<std::pair<std::size_t, int>> dropped;
  std::size_t subblock = 0;
  l.to_server = [&](CanFrame& f) {
    if (f.data[0] == 0xC6) subblock = 0;
    const int seq = f.data[0] & 0x7F;
    if (seq == 1 && f.data[0] != 0xC6 && f.data[0] != 0xC1) ++subblock;
    if (seq == 5 && f.data[0] != 0xC6 && dropped.insert({subblock, seq}).second) return false;
    return true;
  };
  bool done = false;
  std::error_code ec;
  l.client.download(
      0x2001, 0, blob,
      [&](std::error_code e, uint16_t, uint8_t, std::span<const uint8_t>) {
        ec = e;
        done = true;
      },
      true);
  l.run(done);
  ASSERT_TRUE(done);
  ASSERT_FALSE(ec) << ec.message();
  EXPECT_EQ(l.od.find(0x2001, 0)->value, blob);
  EXPECT_GE(l.client.block_stats().repeated, 2u);
  // Upload: drop segment 3 of the first two sub-blocks the server sends.
  l.to_server = [](CanFrame&) { return true; };
  int seg3 = 0;
  l.to_client = [&](CanFrame& f) {
    const bool segment = (f.data[0] & 0x7F) == 3 && f.data[0] != 0xC6 && f.data[0] != 0x80;
    return !(segment && seg3++ < 2);
  };
  done = false;
  std::vector<uint8_t> got;
  l.client.upload(
      0x2001, 0,
      [&](std::error_code e, uint16_t, uint8_t, std::span<const uint8_t> d) {
        ec = e;
        got.assign(d.begin(), d.end());
        done = true;
      },
      true);
  l.run(done);
  ASSERT_TRUE(done);
  ASSERT_FALSE(ec) << ec.message();
  EXPECT_EQ(got, blob);
  EXPECT_GE(l.client.block_stats().repeated, 4u);
}

TEST(SdoBlock, CorruptedDataIsACrcError) {
  Link l;
  std::vector<uint8_t> blob(300, 0x11);
  bool flipped = false;
  l.to_server = [&](CanFrame& f) {  // flip one data bit of segment 7 once
    if ((f.data[0] & 0x7F) == 7 && f.data[0] != 0xC6 && !flipped) {
      f.data[3] ^= 0x01;
      flipped = true;
    }
    return true;
  };
  bool done = false;
  std::error_code ec;
  l.client.download(
      0x2001, 0, blob,
      [&](std::error_code e, uint16_t, uint8_t, std::span<const uint8_t>) {
        ec = e;
        done = true;
      },
      true);
  l.run(done);
  ASSERT_TRUE(done);
  EXPECT_EQ(ec, SdoErrc::block_crc);
  EXPECT_TRUE(l.od.find(0x2001, 0)->value.empty());  // nothing written
  // Upload with a corrupted segment: the client detects it.
  l.od.find(0x2001, 0);
  ASSERT_FALSE(l.od.write(0x2001, 0, blob));
  l.to_server = [](CanFrame&) { return true; };
  flipped = false;
  l.to_client = [&](CanFrame& f) {
    if ((f.data[0] & 0x7F) == 9 && f.data[0] != 0xC6 && !flipped) {
      f.data[5] ^= 0x80;
      flipped = true;
    }
    return true;
  };
  done = false;
  l.client.upload(
      0x2001, 0,
      [&](std::error_code e, uint16_t, uint8_t, std::span<const uint8_t>) {
        ec = e;
        done = true;
      },
      true);
  l.run(done);
  ASSERT_TRUE(done);
  EXPECT_EQ(ec, SdoErrc::block_crc);
}

TEST(SdoBlock, ServerWithoutBlockTransferGetsASegmentedOne) {
  Link l;
  // A server that answers every block request with "command specifier not valid".
  std::size_t refused = 0;
  l.to_server = [&](CanFrame& f) {
    const uint8_t ccs = f.data[0] >> 5;
    if (ccs == 5 || ccs == 6) {
      ++refused;
      CanFrame a =
          CanFrame::make(0x584, {0x80, f.data[1], f.data[2], f.data[3], 0x01, 0x00, 0x04, 0x05});
      l.stx.push(a);
      return false;
    }
    return true;
  };
  std::vector<uint8_t> blob(40, 0x77);
  bool done = false;
  std::error_code ec;
  l.client.download(
      0x2001, 0, blob,
      [&](std::error_code e, uint16_t, uint8_t, std::span<const uint8_t>) {
        ec = e;
        done = true;
      },
      true);
  l.run(done);
  ASSERT_TRUE(done);
  EXPECT_FALSE(ec) << ec.message();
  EXPECT_EQ(l.od.find(0x2001, 0)->value, blob);
  EXPECT_EQ(refused, 1u);
  EXPECT_EQ(l.client.block_stats().fallbacks, 1u);
}

}  // namespace
}  // namespace krcell::canopen::test
