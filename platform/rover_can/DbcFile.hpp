#pragma once
// A small DBC reader and a generic, table-driven signal extractor. GROUND / TEST CODE ONLY: it
// allocates (std::string, std::vector) and is never linked into flight code. Used to check the
// C++ codec against docs/can/rover.dbc, to decode third-party logs (e.g. a vehicle's DBC), and as
// the reference decoder in the decode benchmark.
//
// Understood: BO_ (messages; bit 31 of the id marks an extended id), SG_ (signals, including a
// multiplexer indicator which is kept but not interpreted), VAL_ (value tables), BU_ (nodes).
// Everything else is skipped. Bit numbering as in DBC: Intel (@1) start = LSB, Motorola (@0)
// start = MSB in sawtooth numbering. Extraction walks bit by bit, so it shares no code (and no
// assumption) with the hand-written codec it checks.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace slipnav::dbc {

struct Signal {
  std::string name;
  std::string multiplex;  // "", "M" or "m<n>"
  int start_bit = 0;
  int length = 0;
  bool little_endian = true;  // @1 Intel, @0 Motorola
  bool is_signed = false;
  double factor = 1;
  double offset = 0;
  double min = 0;
  double max = 0;
  std::string unit;
  std::vector<std::string> receivers;
};

struct Message {
  std::uint32_t id = 0;  // without the extended flag
  bool extended = false;
  std::string name;
  int dlc = 0;
  std::string transmitter;
  std::vector<Signal> signals;
  const Signal* find(const std::string& signal_name) const;
};

struct Database {
  std::string version;
  std::vector<std::string> nodes;
  std::vector<Message> messages;
  // (message id, signal name) -> value -> label
  std::map<std::pair<std::uint32_t, std::string>, std::map<long long, std::string>> value_tables;
  int skipped_lines = 0;  // lines not understood (comments, attributes, ...)
  const Message* find(std::uint32_t id) const;
};

// Parses DBC text. false (and a message naming the line) on a malformed BO_/SG_/VAL_ line.
bool parse_dbc(const std::string& text, Database& db, std::string* error);
bool load_dbc(const std::string& path, Database& db, std::string* error);

// Generic extraction from a payload of dlc bytes. false when the signal lies outside the payload.
bool extract_raw(const Signal& s, const std::uint8_t* data, int dlc, std::uint64_t& raw);
double raw_to_phys(const Signal& s, std::uint64_t raw);
bool extract_phys(const Signal& s, const std::uint8_t* data, int dlc, double& value);
// Generic insertion (clears the signal's bits first).
bool insert_raw(const Signal& s, std::uint64_t raw, std::uint8_t* data, int dlc);

}  // namespace slipnav::dbc
