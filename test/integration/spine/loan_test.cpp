// A CameraImage written by loan (its C++ bytes handed over, no serialization) arrives intact at a
// data-sharing reader that reads it zero-copy and at a reader without data-sharing that decodes
// the same bytes as CDR from a transport (SHM here; UDP carries the same bytes to another host or
// to Cyclone DDS).
// A type whose C++ layout is not its CDR encoding is not offered for loans at all
// (services/runtime/type_layout.hpp). Real Fast DDS, loopback profile, intra-process delivery off
// so that nothing takes the shortcut inside one process.
#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <mutex>
#include <thread>

#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "nao.h"
#include "services/runtime/participant.hpp"
#include "test/support/dds.hpp"

using namespace naostack;
using namespace std::chrono_literals;
namespace fdds = eprosima::fastdds::dds;

namespace {

constexpr const char* kTopic = "test/loaned_image";

struct Seen {
  uint32_t seq = 0;
  uint64_t stamp_ns = 0, driver_sequence = 0;
  uint32_t width = 0, height = 0, camera = 0;
  bool cm_valid = false;
  float focal_px_x = 0, translation_z = 0;
  bool data_as_written = false;
};

// What the writer puts into sample number `seq`.
void fill(nao::CameraImage& img, uint32_t seq)
{
  img.header().seq(seq);
  img.header().stamp_ns(1'000'000'000ull * seq + 7);
  img.driver_sequence(5'000'000'000ull + seq);
  img.width(640);
  img.height(480);
  img.camera(1);
  img.camera_matrix().valid(true);
  img.camera_matrix().focal_px_x(560.5f);
  img.camera_matrix().translation_m()[2] = 0.47f;
  for (size_t i = 0; i < img.data().size(); ++i) img.data()[i] = static_cast<uint8_t>(i * 31 + seq);
}

Seen seen_of(const nao::CameraImage& img)
{
  Seen s;
  s.seq = img.header().seq();
  s.stamp_ns = img.header().stamp_ns();
  s.driver_sequence = img.driver_sequence();
  s.width = img.width();
  s.height = img.height();
  s.camera = img.camera();
  s.cm_valid = img.camera_matrix().valid();
  s.focal_px_x = img.camera_matrix().focal_px_x();
  s.translation_z = img.camera_matrix().translation_m()[2];
  s.data_as_written = true;
  for (size_t i = 0; i < img.data().size(); i += 997) {
    if (img.data()[i] != static_cast<uint8_t>(i * 31 + s.seq)) s.data_as_written = false;
  }
  return s;
}

void expect_as_written(const Seen& s, const char* reader)
{
  SCOPED_TRACE(reader);
  EXPECT_EQ(s.stamp_ns, 1'000'000'000ull * s.seq + 7);
  EXPECT_EQ(s.driver_sequence, 5'000'000'000ull + s.seq);
  EXPECT_EQ(s.width, 640u);
  EXPECT_EQ(s.height, 480u);
  EXPECT_EQ(s.camera, 1u);
  EXPECT_TRUE(s.cm_valid);
  EXPECT_FLOAT_EQ(s.focal_px_x, 560.5f);
  EXPECT_FLOAT_EQ(s.translation_z, 0.47f);
  EXPECT_TRUE(s.data_as_written);
}

// Takes every sample; zero_copy: with a loan of the reader's pool (a data-sharing reader of a plain
// type hands out the shared bytes themselves), else a copy deserialized from CDR.
struct Reader : fdds::DataReaderListener {
  explicit Reader(bool zero_copy) : zero_copy(zero_copy) {}
  bool zero_copy;
  std::mutex mu;
  std::vector<Seen> seen;
  std::unique_ptr<nao::CameraImage> copy = std::make_unique<nao::CameraImage>();

  void on_data_available(fdds::DataReader* r) override
  {
    if (zero_copy) {
      fdds::LoanableSequence<nao::CameraImage> data;
      fdds::SampleInfoSeq infos;
      while (r->take(data, infos) == ReturnCode_t::RETCODE_OK) {
        for (fdds::LoanableCollection::size_type i = 0; i < data.length(); ++i) {
          if (!infos[i].valid_data) continue;
          const Seen s = seen_of(data[i]);
          // Read in place: the writer may have reused the slot meanwhile; then it is not a sample.
          if (r->is_sample_valid(&data[i], &infos[i])) add(s);
        }
        r->return_loan(data, infos);
      }
      return;
    }
    fdds::SampleInfo info;
    while (r->take_next_sample(copy.get(), &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) add(seen_of(*copy));
    }
  }
  void add(const Seen& s)
  {
    std::lock_guard lock(mu);
    seen.push_back(s);
  }
  std::vector<Seen> snapshot()
  {
    std::lock_guard lock(mu);
    return seen;
  }
};

fdds::DataReader* image_reader(runtime::Participant& p, fdds::Subscriber* sub, bool data_sharing, Reader* listener)
{
  fdds::DataReaderQos qos;
  EXPECT_EQ(sub->get_datareader_qos_from_profile("image", qos), ReturnCode_t::RETCODE_OK);
  if (!data_sharing) qos.data_sharing().off();
  return sub->create_datareader(p.topic(kTopic, "nao::CameraImage"), qos, listener);
}

}  // namespace

TEST(Loans, ALoanedCameraImageArrivesIntactZeroCopyAndAsCdr)
{
  test::intra_process_delivery(false);

  // The listeners outlive the participants, whose entities may call them until deleted.
  Reader shared(true), as_cdr(false);
  runtime::Participant writer_p(test::participant_options("loans", "writer"));
  runtime::Participant reader_p(test::participant_options("loans", "readers"));
  fdds::SubscriberQos sq = reader_p.dds()->get_default_subscriber_qos();
  sq.partition().push_back(reader_p.robot().c_str());
  auto* sub = reader_p.dds()->create_subscriber(sq);
  ASSERT_NE(sub, nullptr);
  auto* shared_reader = image_reader(reader_p, sub, true, &shared);
  auto* cdr_reader = image_reader(reader_p, sub, false, &as_cdr);
  ASSERT_NE(shared_reader, nullptr);
  ASSERT_NE(cdr_reader, nullptr);
  ASSERT_TRUE(reader_p.dds()->find_type("nao::CameraImage")->is_plain()) << "registered as plain on the reading side";
  auto* writer = writer_p.create_writer(kTopic, "nao::CameraImage", "image");
  ASSERT_TRUE(test::wait_until(
      [&] {
        fdds::PublicationMatchedStatus m;
        writer->get_publication_matched_status(m);
        return m.current_count == 2;
      },
      15s));
  std::this_thread::sleep_for(200ms);  // the readers match the writer too

  // Best effort: send until both readers have some.
  uint32_t seq = 0;
  ASSERT_TRUE(test::wait_until(
      [&] {
        void* loaned = nullptr;
        EXPECT_EQ(writer->loan_sample(loaned,
                                      fdds::DataWriter::LoanInitializationKind::CONSTRUCTED_LOAN_INITIALIZATION),
                  ReturnCode_t::RETCODE_OK)
            << "CameraImage must be plain";
        if (!loaned) return true;
        fill(*static_cast<nao::CameraImage*>(loaned), ++seq);
        EXPECT_TRUE(writer->write(loaned));
        std::this_thread::sleep_for(30ms);
        return shared.snapshot().size() >= 3 && as_cdr.snapshot().size() >= 3;
      },
      20s))
      << "zero-copy reader " << shared.snapshot().size() << ", CDR reader " << as_cdr.snapshot().size()
      << " samples of " << seq;
  for (const auto& s : shared.snapshot()) expect_as_written(s, "data-sharing reader, zero-copy");
  for (const auto& s : as_cdr.snapshot()) expect_as_written(s, "reader without data-sharing, CDR");

  // Readers first: a writer's pool must outlive the readers that map it.
  sub->delete_datareader(shared_reader);
  sub->delete_datareader(cdr_reader);
  reader_p.dds()->delete_subscriber(sub);
  writer_p.destroy(writer);
}

TEST(Loans, ATypeWhoseMemoryIsNotItsCdrCannotBeLoaned)
{
  // fastddsgen calls JointCommand plain; its MessageHeader has 4 bytes of C++ padding CDR lacks.
  runtime::Participant p(test::participant_options("loans", "writer", 1));
  auto* writer = p.create_writer("test/loaned_command", "nao::JointCommand", "control");
  void* loaned = nullptr;
  EXPECT_EQ(writer->loan_sample(loaned), ReturnCode_t::RETCODE_ILLEGAL_OPERATION);
  EXPECT_EQ(loaned, nullptr);
  EXPECT_FALSE(p.dds()->find_type("nao::JointCommand")->is_plain());
  nao::JointCommand c;
  c.stiffness().fill(0.5f);
  EXPECT_TRUE(writer->write(&c)) << "serialized writes still work";
  p.destroy(writer);
}
