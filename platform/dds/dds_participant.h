#pragma once
// Cyclone DDS domains and participants, owned (RAII).
//
//   DdsDomain domain(id, loopback_config_xml());   // optional: this process's config of domain id
//   DdsParticipant p(id);                          // one per domain id a node talks on
//
// Without a DdsDomain, a participant uses Cyclone's configuration (CYCLONEDDS_URI). A DdsDomain
// must outlive the participants created on its id in this process (deleting it deletes them).
// Several participants of one process may share a domain (tests run both sides of the bridge
// in one process). Errors throw gendp::InitError naming the domain id and Cyclone's error.
// Deleting a participant deletes every reader, writer, topic and waitset created under it.
#include <cstdint>
#include <string>

#include "dds/dds.h"

namespace gendp::dds {

// Loopback-only unicast discovery (no multicast): for tests and single-machine setups.
std::string loopback_config_xml();

// Throws InitError("<what>: <Cyclone error>") if rc < 0; returns rc.
dds_return_t check_dds(dds_return_t rc, const std::string& what);

class DdsDomain {
 public:
  DdsDomain(std::uint32_t domain_id, const std::string& config_xml);
  ~DdsDomain();
  DdsDomain(const DdsDomain&) = delete;
  DdsDomain& operator=(const DdsDomain&) = delete;
  std::uint32_t id() const { return domain_id_; }

 private:
  std::uint32_t domain_id_;
  dds_entity_t domain_ = 0;
};

class DdsParticipant {
 public:
  explicit DdsParticipant(std::uint32_t domain_id);
  ~DdsParticipant();
  DdsParticipant(const DdsParticipant&) = delete;
  DdsParticipant& operator=(const DdsParticipant&) = delete;

  dds_entity_t handle() const { return participant_; }
  std::uint32_t domain_id() const { return domain_id_; }

 private:
  std::uint32_t domain_id_;
  dds_entity_t participant_ = 0;
};

}  // namespace gendp::dds
