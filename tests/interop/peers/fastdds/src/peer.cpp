// fdds_peer: a plain Fast DDS 2.9 (DCPS API) peer for metro_ride's interop tests.
//
// Its types come from msg/**/*.msg (msg2idl.py -> ride_types.idl -> fastddsgen), with the ROS 2
// DDS type names pkg::msg::dds_::T_, so it talks to any ROS 2 style participant (the Rust node,
// the Cyclone DDS Python peer). Start it only through tests/interop/peers/netns.sh: it refuses to run
// outside a network namespace that holds only lo, or without the loopback-only XML profile
// (FASTRTPS_DEFAULT_PROFILES_FILE) being in effect.
//
//   fdds_peer sub TYPE SECS [options]
//       Prints every sample of TYPE (ROS name, e.g. ride_msgs/msg/RideComfort, or RideComfort)
//       received within SECS seconds as one JSON object per line on stdout (fields as in the
//       .msg). Default topic from TYPE: RideComfort rt/ride/comfort, RideRms rt/ride/rms,
//       RideModes rt/ride/modes, DiagnosticArray rt/diagnostics, Clock rt/clock,
//       Float64 rt/train/speed.
//   fdds_peer pub SECS RATE_HZ VALUE... [options]
//       Publishes std_msgs/msg/Float64 on rt/train/speed at RATE_HZ for SECS seconds, cycling
//       through the VALUEs; prints each written sample as a JSON line on stdout.
//   fdds_peer types
//       Lists the ROS types it knows.
// Options:
//   --topic NAME        DDS topic (rt/...), or a ROS topic (/a/b, mapped to rt/a/b)
//   --count N           sub: exit once N samples arrived; pub: stop after N writes
//   --wait-match        pub: wait (within SECS) for a matched reader before the first write
//   --reliability reliable|best_effort   (default reliable)
//   --durability volatile|transient_local (default volatile)
//   --depth N           KEEP_LAST depth (default 10)
//   --enclave DIR       DDS Security (SROS2 enclave DIR: identity_ca.cert.pem, cert.pem, key.pem,
//                       permissions_ca.cert.pem, governance.p7s, permissions.p7s) with the
//                       builtin PKI-DH, Access-Permissions and AES-GCM-GMAC plugins
// Domain: ROS_DOMAIN_ID (default 0). Status lines go to stderr, prefixed "fdds_peer: ".
// Exit: 0 done; 2 usage; 3 sub --count not reached in time (or pub --wait-match unmatched);
// 97 refused (network safety); 1 other errors. SIGINT/SIGTERM end the run early (exit 0).

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "ride_types_json.hpp"

using namespace eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kExitRefused = 97;
std::atomic<bool> g_stop{false};

void on_signal(int) { g_stop = true; }

[[noreturn]] void refuse(const std::string& why) {
  std::cerr << "fdds_peer: refusing to start a DDS participant: " << why
            << " (start it through tests/interop/peers/netns.sh)" << std::endl;
  std::exit(kExitRefused);
}

// Interfaces of this process's network namespace (/proc/self/net/dev follows the namespace;
// /sys/class/net does not).
std::vector<std::string> interfaces() {
  std::ifstream f("/proc/self/net/dev");
  std::vector<std::string> names;
  std::string line;
  int n = 0;
  while (std::getline(f, line)) {
    if (n++ < 2) continue;
    auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    auto name = line.substr(0, colon);
    name.erase(0, name.find_first_not_of(' '));
    names.push_back(name);
  }
  return names;
}

void check_network_safety() {
  auto ifs = interfaces();
  if (ifs.size() != 1 || ifs[0] != "lo") {
    std::string all;
    for (auto& i : ifs) all += i + " ";
    refuse("this network namespace has interfaces besides lo: " + all);
  }
  const char* xml = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE");
  if (xml == nullptr || *xml == '\0') refuse("FASTRTPS_DEFAULT_PROFILES_FILE is not set");
  if (!std::ifstream(xml).good()) refuse(std::string("cannot read ") + xml);
}

// The profile must have replaced the builtin transports (UDP on every interface + SHM).
void check_participant_qos(const DomainParticipantQos& q) {
  if (q.transport().use_builtin_transports)
    refuse("the loopback XML profile did not load (builtin transports still enabled)");
  if (q.transport().user_transports.empty()) refuse("the XML profile defines no transport");
  if (q.wire_protocol().builtin.initialPeersList.empty())
    refuse("the XML profile has no initial peers");
}

struct Options {
  std::string topic;
  long count = -1;
  bool wait_match = false;
  bool reliable = true;
  bool transient_local = false;
  int depth = 10;
  std::string enclave;
};

[[noreturn]] void usage(const std::string& msg = "") {
  if (!msg.empty()) std::cerr << "fdds_peer: " << msg << "\n";
  std::cerr << "usage: fdds_peer sub TYPE SECS [--topic T] [--count N] [QOS]\n"
               "       fdds_peer pub SECS RATE_HZ VALUE... [--topic T] [--count N] "
               "[--wait-match] [QOS]\n"
               "       fdds_peer types\n"
               "QOS: --reliability reliable|best_effort --durability volatile|transient_local "
               "--depth N\n"
               "SECURITY: --enclave DIR (an SROS2 enclave directory)\n";
  std::exit(2);
}

double to_double(const std::string& s, const char* what) {
  try {
    size_t pos = 0;
    double v = std::stod(s, &pos);
    if (pos != s.size()) throw std::invalid_argument(s);
    return v;
  } catch (const std::exception&) {
    usage(std::string("bad ") + what + ": " + s);
  }
}

// Splits argv into positional arguments and options.
std::vector<std::string> parse(int argc, char** argv, Options& o) {
  std::vector<std::string> pos;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage("missing value for " + a);
      return argv[++i];
    };
    if (a == "--topic") {
      o.topic = value();
    } else if (a == "--count") {
      o.count = static_cast<long>(to_double(value(), "--count"));
    } else if (a == "--wait-match") {
      o.wait_match = true;
    } else if (a == "--reliability") {
      auto v = value();
      if (v != "reliable" && v != "best_effort") usage("bad --reliability " + v);
      o.reliable = v == "reliable";
    } else if (a == "--durability") {
      auto v = value();
      if (v != "volatile" && v != "transient_local") usage("bad --durability " + v);
      o.transient_local = v == "transient_local";
    } else if (a == "--depth") {
      o.depth = static_cast<int>(to_double(value(), "--depth"));
      if (o.depth < 1) usage("--depth must be >= 1");
    } else if (a == "--enclave") {
      o.enclave = value();
    } else if (a.size() > 2 && a.compare(0, 2, "--") == 0) {
      usage("unknown option " + a);
    } else {
      pos.push_back(a);
    }
  }
  return pos;
}

std::string dds_topic(const std::string& t) {
  if (!t.empty() && t[0] == '/') return "rt" + t;
  return t;
}

std::string full_type_name(const std::string& t) {
  if (std::count(t.begin(), t.end(), '/') == 2) return t;
  if (std::count(t.begin(), t.end(), '/') == 1) {
    auto slash = t.find('/');
    return t.substr(0, slash) + "/msg" + t.substr(slash);
  }
  for (const char* n : ride_json::kTypeNames) {
    std::string s(n);
    if (s.substr(s.rfind('/') + 1) == t) return s;
  }
  return t;
}

std::string default_topic(const std::string& type) {
  static const std::map<std::string, std::string> m = {
      {"ride_msgs/msg/RideComfort", "rt/ride/comfort"},
      {"ride_msgs/msg/RideRms", "rt/ride/rms"},
      {"ride_msgs/msg/RideModes", "rt/ride/modes"},
      {"diagnostic_msgs/msg/DiagnosticArray", "rt/diagnostics"},
      {"rosgraph_msgs/msg/Clock", "rt/clock"},
      {"std_msgs/msg/Float64", "rt/train/speed"},
  };
  auto it = m.find(type);
  return it == m.end() ? "" : it->second;
}

int domain_id() {
  const char* d = std::getenv("ROS_DOMAIN_ID");
  if (d == nullptr || *d == '\0') return 0;
  char* end = nullptr;
  long v = std::strtol(d, &end, 10);
  if (*end != '\0' || v < 0 || v > 232) usage(std::string("bad ROS_DOMAIN_ID ") + d);
  return static_cast<int>(v);
}

template <class Q>
void apply_qos(Q& q, const Options& o) {
  q.reliability().kind = o.reliable ? RELIABLE_RELIABILITY_QOS : BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind = o.transient_local ? TRANSIENT_LOCAL_DURABILITY_QOS
                                          : VOLATILE_DURABILITY_QOS;
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.history().depth = o.depth;
}

// The Fast DDS 2.9 DDS Security properties for the SROS2 enclave `dir` (the file names rmw_fastrtps
// uses).
void apply_security(DomainParticipantQos& q, const std::string& dir) {
  auto file = [&](const char* name) { return "file://" + dir + "/" + name; };
  auto& p = q.properties().properties();
  p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", file("identity_ca.cert.pem"));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", file("cert.pem"));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", file("key.pem"));
  p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca",
                 file("permissions_ca.cert.pem"));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", file("governance.p7s"));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", file("permissions.p7s"));
  p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

// Participant, topic, and clean-up in the right order.
struct Session {
  DomainParticipant* participant = nullptr;
  Topic* topic = nullptr;
  Publisher* publisher = nullptr;
  Subscriber* subscriber = nullptr;
  DataWriter* writer = nullptr;
  DataReader* reader = nullptr;

  Session(TypeSupport type, const std::string& topic_name, const std::string& enclave) {
    check_network_safety();
    auto* factory = DomainParticipantFactory::get_instance();
    if (factory->load_profiles() != ReturnCode_t::RETCODE_OK)
      refuse("Fast DDS could not load the XML profiles");
    DomainParticipantQos pqos;
    factory->get_default_participant_qos(pqos);
    check_participant_qos(pqos);
    if (!enclave.empty()) apply_security(pqos, enclave);
    int domain = domain_id();
    participant = factory->create_participant(domain, pqos);
    if (participant == nullptr) throw std::runtime_error("create_participant failed");
    check_participant_qos(participant->get_qos());
    if (type.register_type(participant) != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("register_type failed");
    topic = participant->create_topic(topic_name, type.get_type_name(), TOPIC_QOS_DEFAULT);
    if (topic == nullptr) throw std::runtime_error("create_topic failed");
    std::cerr << "fdds_peer: domain " << domain << ", topic " << topic_name << ", type "
              << type.get_type_name()
              << (enclave.empty() ? std::string() : ", DDS Security enclave " + enclave)
              << std::endl;
  }

  ~Session() {
    if (participant == nullptr) return;
    if (writer) publisher->delete_datawriter(writer);
    if (reader) subscriber->delete_datareader(reader);
    if (publisher) participant->delete_publisher(publisher);
    if (subscriber) participant->delete_subscriber(subscriber);
    if (topic) participant->delete_topic(topic);
    DomainParticipantFactory::get_instance()->delete_participant(participant);
  }
};

bool expired(Clock::time_point deadline) { return g_stop || Clock::now() >= deadline; }

int run_sub(const std::string& type_name, double secs, const Options& o) {
  int rc = 0;
  bool known = ride_json::with_type(type_name, [&](auto tag) {
    using T = typename decltype(tag)::type;
    using P = typename decltype(tag)::pubsub;
    std::string topic_name = dds_topic(o.topic.empty() ? default_topic(type_name) : o.topic);
    if (topic_name.empty()) usage("no default topic for " + type_name + "; give --topic");
    auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                       std::chrono::duration<double>(secs));
    Session s(TypeSupport(new P()), topic_name, o.enclave);
    s.subscriber = s.participant->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
    DataReaderQos rq = DATAREADER_QOS_DEFAULT;
    apply_qos(rq, o);
    s.reader = s.subscriber->create_datareader(s.topic, rq);
    if (s.reader == nullptr) throw std::runtime_error("create_datareader failed");
    std::cerr << "fdds_peer: reader ready" << std::endl;

    long received = 0;
    int32_t matched = 0;
    T sample;
    SampleInfo info;
    while (!expired(deadline) && (o.count < 0 || received < o.count)) {
      SubscriptionMatchedStatus st;
      s.reader->get_subscription_matched_status(st);
      if (st.current_count != matched) {
        matched = st.current_count;
        std::cerr << "fdds_peer: matched writers " << matched << std::endl;
      }
      if (!s.reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 100000000)))
        continue;
      while ((o.count < 0 || received < o.count) &&
             s.reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        ++received;
        std::ostringstream line;
        ride_json::write_value(line, sample);
        std::cout << line.str() << std::endl;  // one line per sample, flushed
      }
    }
    std::cerr << "fdds_peer: received " << received << " samples" << std::endl;
    if (o.count >= 0 && received < o.count && !g_stop) rc = 3;
  });
  if (!known) usage("unknown type " + type_name);
  return rc;
}

int run_pub(double secs, double rate, const std::vector<double>& values, const Options& o) {
  using T = std_msgs::msg::dds_::Float64_;
  std::string topic_name = dds_topic(o.topic.empty() ? "rt/train/speed" : o.topic);
  auto start = Clock::now();
  auto deadline = start + std::chrono::duration_cast<Clock::duration>(
                              std::chrono::duration<double>(secs));
  Session s(TypeSupport(new std_msgs::msg::dds_::Float64_PubSubType()), topic_name, o.enclave);
  s.publisher = s.participant->create_publisher(PUBLISHER_QOS_DEFAULT);
  DataWriterQos wq = DATAWRITER_QOS_DEFAULT;
  apply_qos(wq, o);
  s.writer = s.publisher->create_datawriter(s.topic, wq);
  if (s.writer == nullptr) throw std::runtime_error("create_datawriter failed");
  std::cerr << "fdds_peer: writer ready" << std::endl;

  PublicationMatchedStatus st;
  if (o.wait_match) {
    while (!expired(deadline)) {
      s.writer->get_publication_matched_status(st);
      if (st.current_count > 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    s.writer->get_publication_matched_status(st);
    if (st.current_count == 0) {
      std::cerr << "fdds_peer: no reader matched within " << secs << " s" << std::endl;
      return 3;
    }
    std::cerr << "fdds_peer: matched readers " << st.current_count << std::endl;
  }
  auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate));
  auto next = Clock::now();
  long written = 0;
  while (!expired(deadline) && (o.count < 0 || written < o.count)) {
    T msg;
    msg.data(values[static_cast<size_t>(written) % values.size()]);
    if (s.writer->write(&msg)) {
      ++written;
      std::ostringstream line;
      ride_json::write_value(line, msg);
      std::cout << line.str() << std::endl;
    } else {
      std::cerr << "fdds_peer: write failed" << std::endl;
    }
    next += period;
    while (!expired(deadline) && Clock::now() < next)
      std::this_thread::sleep_for(std::min<Clock::duration>(next - Clock::now(),
                                                            std::chrono::milliseconds(50)));
  }
  // Let reliable readers acknowledge the last samples before the writer goes away. A reader
  // whose half of discovery lags (it has not yet seen this writer's SEDP announcement, up to a
  // builtin heartbeat period later) acknowledges only once it has, so allow the rest of the
  // run, at least 2 s; a reader that has everything ends the wait at once.
  auto grace = std::max<Clock::duration>(deadline - Clock::now(), std::chrono::seconds(2));
  auto grace_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(grace).count();
  s.writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(
      static_cast<int32_t>(grace_ns / 1000000000), static_cast<uint32_t>(grace_ns % 1000000000)));
  s.writer->get_publication_matched_status(st);
  std::cerr << "fdds_peer: wrote " << written << " samples, matched readers "
            << st.current_count << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  Options o;
  auto pos = parse(argc, argv, o);
  if (pos.empty()) usage();
  try {
    if (pos[0] == "types") {
      for (const char* n : ride_json::kTypeNames) std::cout << n << "\n";
      return 0;
    }
    if (pos[0] == "sub") {
      if (pos.size() != 3) usage("sub needs TYPE SECS");
      return run_sub(full_type_name(pos[1]), to_double(pos[2], "SECS"), o);
    }
    if (pos[0] == "pub") {
      if (pos.size() < 4) usage("pub needs SECS RATE_HZ VALUE...");
      double secs = to_double(pos[1], "SECS");
      double rate = to_double(pos[2], "RATE_HZ");
      if (!(rate > 0)) usage("RATE_HZ must be > 0");
      std::vector<double> values;
      for (size_t i = 3; i < pos.size(); ++i) values.push_back(to_double(pos[i], "VALUE"));
      return run_pub(secs, rate, values, o);
    }
    usage("unknown command " + pos[0]);
  } catch (const std::exception& e) {
    std::cerr << "fdds_peer: error: " << e.what() << std::endl;
    return 1;
  }
}
