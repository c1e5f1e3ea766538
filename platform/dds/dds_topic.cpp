#include "platform/dds/dds_topic.h"

#include <chrono>
#include <thread>

#include "core/init_error.h"

namespace gendp::dds {

namespace {

dds_duration_t to_duration(double seconds) {
  return static_cast<dds_duration_t>(seconds * 1e9);
}

struct QosDeleter {
  void operator()(dds_qos_t* q) const { dds_delete_qos(q); }
};
using QosPtr = std::unique_ptr<dds_qos_t, QosDeleter>;

QosPtr make_qos(const StreamQos& s, const std::string& topic) {
  if (s.depth < 1) throw InitError("topic " + topic + ": QoS keep-last depth must be >= 1");
  if (!(s.deadline_s >= 0.0)) throw InitError("topic " + topic + ": QoS deadline must be >= 0");
  QosPtr q(dds_create_qos());
  dds_qset_reliability(q.get(), s.reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       to_duration(0.1));
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, s.depth);
  if (s.deadline_s > 0.0) dds_qset_deadline(q.get(), to_duration(s.deadline_s));
  dds_qset_durability(q.get(),
                      s.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  return q;
}

DdsEntity make_topic(const DdsParticipant& p, const dds_topic_descriptor_t* desc,
                     const std::string& name) {
  return DdsEntity(check_dds(dds_create_topic(p.handle(), desc, name.c_str(), nullptr, nullptr),
                             "topic " + name + " (" + desc->m_typename + "): cannot create"));
}

}  // namespace

StreamQos image_qos() {
  return {false, 1, 0.2, false};
}
StreamQos camera_info_qos() {
  return {true, 1, 0.0, true};
}
StreamQos state_qos() {
  return {false, 1, 0.2, false};
}
StreamQos action_qos() {
  return {true, 8, 0.2, false};
}

DdsEntity& DdsEntity::operator=(DdsEntity&& o) noexcept {
  if (this != &o) {
    reset();
    e_ = o.e_;
    o.e_ = 0;
  }
  return *this;
}

void DdsEntity::reset() {
  if (e_ > 0) dds_delete(e_);
  e_ = 0;
}

UntypedWriter::UntypedWriter(const DdsParticipant& p, const dds_topic_descriptor_t* desc,
                             const std::string& topic, const StreamQos& qos)
    : name_(topic), topic_(make_topic(p, desc, topic)) {
  const QosPtr q = make_qos(qos, topic);
  writer_ = DdsEntity(check_dds(dds_create_writer(p.handle(), topic_.get(), q.get(), nullptr),
                                "topic " + topic + ": cannot create a writer"));
}

int UntypedWriter::matched_readers() const {
  dds_publication_matched_status_t st;
  if (dds_get_publication_matched_status(writer_.get(), &st) < 0) return 0;
  return static_cast<int>(st.current_count);
}

bool UntypedWriter::wait_for_readers(int n, double timeout_s) const {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (matched_readers() < n) {
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

UntypedReader::UntypedReader(const DdsParticipant& p, const dds_topic_descriptor_t* desc,
                             const std::string& topic, const StreamQos& qos)
    : name_(topic), topic_(make_topic(p, desc, topic)) {
  const QosPtr q = make_qos(qos, topic);
  reader_ = DdsEntity(check_dds(dds_create_reader(p.handle(), topic_.get(), q.get(), nullptr),
                                "topic " + topic + ": cannot create a reader"));
  waitset_ = DdsEntity(check_dds(dds_create_waitset(p.handle()), "topic " + topic + ": waitset"));
  condition_ = DdsEntity(check_dds(dds_create_readcondition(reader_.get(), DDS_ANY_STATE),
                                   "topic " + topic + ": condition"));
  check_dds(dds_waitset_attach(waitset_.get(), condition_.get(), 0),
            "topic " + topic + ": waitset attach");
}

bool UntypedReader::wait(double timeout_s) const {
  dds_attach_t triggered = 0;
  const dds_return_t n =
      dds_waitset_wait(waitset_.get(), &triggered, 1, to_duration(timeout_s > 0 ? timeout_s : 0));
  return n > 0;
}

int UntypedReader::matched_writers() const {
  dds_subscription_matched_status_t st;
  if (dds_get_subscription_matched_status(reader_.get(), &st) < 0) return 0;
  return static_cast<int>(st.current_count);
}

std::int64_t UntypedReader::deadline_missed() const {
  dds_requested_deadline_missed_status_t st;
  if (dds_get_requested_deadline_missed_status(reader_.get(), &st) < 0) return 0;
  return st.total_count;
}

}  // namespace gendp::dds
