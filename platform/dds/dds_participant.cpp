#include "platform/dds/dds_participant.h"

#include "core/init_error.h"

namespace gendp::dds {

std::string loopback_config_xml() {
  return "<CycloneDDS><Domain id=\"any\">"
         "<General><Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces>"
         "<AllowMulticast>false</AllowMulticast></General>"
         "<Discovery><ParticipantIndex>auto</ParticipantIndex>"
         "<MaxAutoParticipantIndex>50</MaxAutoParticipantIndex>"
         "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>"
         // Camera frames are ~1 MB: a larger receive buffer (up to the kernel's limit) keeps
         // best-effort frames from being lost in bursts of 16 images per instant.
         "<Internal><SocketReceiveBufferSize min=\"default\" max=\"8MB\"/></Internal>"
         "</Domain></CycloneDDS>";
}

dds_return_t check_dds(dds_return_t rc, const std::string& what) {
  if (rc < 0) throw InitError(what + ": " + dds_strretcode(rc));
  return rc;
}

DdsDomain::DdsDomain(std::uint32_t domain_id, const std::string& config_xml)
    : domain_id_(domain_id) {
  const dds_entity_t d = dds_create_domain(domain_id, config_xml.c_str());
  if (d < 0) {
    throw InitError(
        "DDS domain " + std::to_string(domain_id) +
        ": cannot create the domain with the given config (" + dds_strretcode(d) +
        (d == DDS_RETCODE_PRECONDITION_NOT_MET ? ": it already exists in this process" : "") + ")");
  }
  domain_ = d;
}

DdsDomain::~DdsDomain() {
  dds_delete(domain_);
}

DdsParticipant::DdsParticipant(std::uint32_t domain_id) : domain_id_(domain_id) {
  participant_ =
      check_dds(dds_create_participant(domain_id, nullptr, nullptr),
                "DDS domain " + std::to_string(domain_id) + ": cannot create a participant");
}

DdsParticipant::~DdsParticipant() {
  dds_delete(participant_);
}

}  // namespace gendp::dds
