#pragma once
// Typed Cyclone DDS writers and readers with a QoS per stream, owned (RAII).
//
//   DdsWriter<sensor_msgs_msg_dds__Image_> w(participant, "rt/left_top_view/color/image_raw",
//                                            image_qos());
//   w.write(sample);                        // serialised at once: sample may point at caller
//   memory DdsReader<sensor_msgs_msg_dds__Image_> r(participant, topic, image_qos()); r.wait(0.1);
//   // until data is available or 0.1 s passed r.take([](const auto& msg, const dds_sample_info_t&
//   info) { ... });   // loaned samples
//
// T is an idlc-generated C type with a TopicType<T> specialisation (platform/dds/dds_types.h).
// Construction errors throw InitError naming the topic; write / take return Cyclone's status
// (the control loop never throws). Destruction deletes the reader / writer, then its topic.
#include <cstdint>
#include <memory>
#include <string>

#include "dds/dds.h"
#include "platform/dds/dds_participant.h"

namespace gendp::dds {

// The per-stream QoS policies gendp sets (everything else is Cyclone's default).
struct StreamQos {
  bool reliable = true;
  int depth = 1;                 // keep-last depth
  double deadline_s = 0.0;       // 0: no deadline
  bool transient_local = false;  // late joiners get the last sample (ROS 2 "latched")
};

// Camera images: best-effort, keep-last 1, a 10 Hz stream's deadline of 2 periods.
StreamQos image_qos();
// Camera info / camera pose: reliable, keep-last 1, transient-local (a late deploy gets them).
StreamQos camera_info_qos();
// Joint states and EE poses: best-effort, keep-last 1, deadline 2 periods of 10 Hz.
StreamQos state_qos();
// Action chunks: reliable, keep-last 8, deadline 0.2 s (the arm's watchdog).
StreamQos action_qos();

// Cyclone entity handle deleted on destruction.
class DdsEntity {
 public:
  DdsEntity() = default;
  explicit DdsEntity(dds_entity_t e) : e_(e) {}
  ~DdsEntity() { reset(); }
  DdsEntity(DdsEntity&& o) noexcept : e_(o.e_) { o.e_ = 0; }
  DdsEntity& operator=(DdsEntity&& o) noexcept;
  DdsEntity(const DdsEntity&) = delete;
  DdsEntity& operator=(const DdsEntity&) = delete;
  dds_entity_t get() const { return e_; }
  void reset();

 private:
  dds_entity_t e_ = 0;
};

template <typename T>
struct TopicType;  // static const dds_topic_descriptor_t* descriptor();

// The untyped parts (topic + QoS + entity), shared by every T.
class UntypedWriter {
 public:
  UntypedWriter(const DdsParticipant& p, const dds_topic_descriptor_t* desc,
                const std::string& topic, const StreamQos& qos);
  dds_return_t write(const void* sample) const { return dds_write(writer_.get(), sample); }
  // Readers currently matched (discovery is asynchronous).
  int matched_readers() const;
  // Blocks until at least n readers match or timeout_s passes; returns whether they did.
  bool wait_for_readers(int n, double timeout_s) const;
  const std::string& topic() const { return name_; }

 private:
  std::string name_;
  DdsEntity topic_;  // deleted after the writer (members are destroyed in reverse order)
  DdsEntity writer_;
};

class UntypedReader {
 public:
  UntypedReader(const DdsParticipant& p, const dds_topic_descriptor_t* desc,
                const std::string& topic, const StreamQos& qos);
  // Waits until data is available or timeout_s passes; true if data is available.
  bool wait(double timeout_s) const;
  int matched_writers() const;
  // Requested-deadline misses so far (Cyclone's total count).
  std::int64_t deadline_missed() const;
  dds_entity_t handle() const { return reader_.get(); }
  const std::string& topic() const { return name_; }

 private:
  std::string name_;
  DdsEntity topic_;
  DdsEntity reader_;
  DdsEntity waitset_, condition_;
};

template <typename T>
class DdsWriter {
 public:
  DdsWriter(const DdsParticipant& p, const std::string& topic, const StreamQos& qos)
      : w_(p, TopicType<T>::descriptor(), topic, qos) {}
  dds_return_t write(const T& sample) const { return w_.write(&sample); }
  int matched_readers() const { return w_.matched_readers(); }
  bool wait_for_readers(int n, double timeout_s) const { return w_.wait_for_readers(n, timeout_s); }
  const std::string& topic() const { return w_.topic(); }

 private:
  UntypedWriter w_;
};

template <typename T>
class DdsReader {
 public:
  DdsReader(const DdsParticipant& p, const std::string& topic, const StreamQos& qos)
      : r_(p, TopicType<T>::descriptor(), topic, qos) {}
  bool wait(double timeout_s) const { return r_.wait(timeout_s); }
  // Takes every available sample (loaned from Cyclone, valid only inside fn) and calls
  // fn(const T&, const dds_sample_info_t&) for those with valid data. Returns the number of
  // valid samples, or Cyclone's negative status.
  template <typename Fn>
  int take(Fn&& fn) const {
    constexpr int kBatch = 16;
    int total = 0;
    for (;;) {
      void* samples[kBatch] = {};
      dds_sample_info_t infos[kBatch];
      const int n = dds_take(r_.handle(), samples, infos, kBatch, kBatch);
      if (n <= 0) return n < 0 ? n : total;
      for (int i = 0; i < n; ++i) {
        if (infos[i].valid_data) {
          fn(*static_cast<const T*>(samples[i]), infos[i]);
          ++total;
        }
      }
      dds_return_loan(r_.handle(), samples, n);
      if (n < kBatch) return total;
    }
  }
  int matched_writers() const { return r_.matched_writers(); }
  std::int64_t deadline_missed() const { return r_.deadline_missed(); }
  const std::string& topic() const { return r_.topic(); }

 private:
  UntypedReader r_;
};

}  // namespace gendp::dds
