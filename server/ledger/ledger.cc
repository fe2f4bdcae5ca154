// The ledger's file, its writes and the catalogue seed. The reads are in
// ledger_queries.cc.
#include "ledger/ledger.h"

#include <chrono>
#include <fstream>
#include <random>
#include <type_traits>

#include "ledger/migrations.h"

namespace checkout::ledger {
namespace {

using nlohmann::json;

std::string now_iso() {
  const auto now = std::chrono::system_clock::now();
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count();
  const std::time_t secs = static_cast<std::time_t>(ms / 1000);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms % 1000));
  return buf;
}

// Sortable by creation time, unique across restarts: co_20261214T014512Z_3fa9c1d2.
std::string new_checkout_id(const std::string& at) {
  static thread_local std::mt19937_64 rng{std::random_device{}()};
  std::string compact;
  for (char ch : at.substr(0, 19))
    if (ch != '-' && ch != ':') compact += ch;
  char suffix[16];
  std::snprintf(suffix, sizeof suffix, "%08x", static_cast<unsigned>(rng()));
  return "co_" + compact + "Z_" + suffix;
}

constexpr int kMaxStoredDepth = 64;

// What a plugin or client said, made storable: strings (and keys) as valid UTF-8,
// a value that failed to parse (discarded) as null, nesting cut at a depth that
// SQLite's json_valid and a recursive printer both survive.
json storable(const json& j, int depth = 0) {
  switch (j.type()) {
    case json::value_t::discarded: return nullptr;
    case json::value_t::string: return valid_utf8(j.get_ref<const std::string&>());
    case json::value_t::object: {
      if (depth >= kMaxStoredDepth) return "(nested too deep)";
      json o = json::object();
      for (const auto& [k, v] : j.items()) o[valid_utf8(k)] = storable(v, depth + 1);
      return o;
    }
    case json::value_t::array: {
      if (depth >= kMaxStoredDepth) return "(nested too deep)";
      json a = json::array();
      for (const auto& v : j) a.push_back(storable(v, depth + 1));
      return a;
    }
    default: return j;
  }
}

std::optional<std::string> valid_utf8_opt(const std::optional<std::string>& s) {
  if (!s) return std::nullopt;
  return valid_utf8(*s);
}

bool is_gtin14_text(const std::string& g) {
  return g.size() == 14 && g.find_first_not_of("0123456789") == std::string::npos;
}

// The catalogue is reference data: a known GTIN gets the new name and price.
constexpr const char* kUpsertProduct =
    "INSERT INTO products (gtin14, name, price_cents, currency, pack_a_mm, pack_b_mm, pack_c_mm) "
    "VALUES (?,?,?,?,?,?,?) "
    "ON CONFLICT (gtin14) DO UPDATE SET name = excluded.name, price_cents = excluded.price_cents, "
    "currency = excluded.currency, pack_a_mm = excluded.pack_a_mm, pack_b_mm = excluded.pack_b_mm, "
    "pack_c_mm = excluded.pack_c_mm";

Statement& bind_product(Statement& s, const Product& p) {
  s.bind(1, std::string_view(p.gtin14))
      .bind(2, std::string_view(p.name))
      .bind(3, p.price_cents)
      .bind(4, std::string_view(p.currency));
  for (int i = 0; i < 3; ++i)
    s.bind(5 + i, p.pack_mm ? std::optional<int64_t>((*p.pack_mm)[i]) : std::nullopt);
  return s;
}

// A catalogue entry's "pack_mm": three sides, each a whole number of mm in 1..5000.
std::array<int64_t, 3> pack_of(const json& j) {
  if (!j.is_array() || j.size() != 3)
    throw LedgerError("pack_mm must be an array of three sides in mm, got " + j.dump());
  std::array<int64_t, 3> mm{};
  for (int i = 0; i < 3; ++i) {
    if (!j[i].is_number_integer() || j[i].get<int64_t>() < 1 || j[i].get<int64_t>() > 5000)
      throw LedgerError("pack_mm sides must be whole mm in 1..5000, got " + j.dump());
    mm[i] = j[i].get<int64_t>();
  }
  return mm;
}

}  // namespace

std::string valid_utf8(std::string_view in) {
  std::string out;
  out.reserve(in.size());
  const auto* p = reinterpret_cast<const unsigned char*>(in.data());
  const size_t n = in.size();
  size_t i = 0;
  while (i < n) {
    const unsigned char c = p[i];
    size_t len = 0;
    unsigned char lo = 0x80, hi = 0xBF;  // the allowed range of the second byte
    if (c < 0x80) len = 1;
    else if (c >= 0xC2 && c <= 0xDF) len = 2;
    else if (c == 0xE0) len = 3, lo = 0xA0;
    else if (c >= 0xE1 && c <= 0xEC) len = 3;
    else if (c == 0xED) len = 3, hi = 0x9F;
    else if (c >= 0xEE && c <= 0xEF) len = 3;
    else if (c == 0xF0) len = 4, lo = 0x90;
    else if (c >= 0xF1 && c <= 0xF3) len = 4;
    else if (c == 0xF4) len = 4, hi = 0x8F;
    bool ok = len > 0 && i + len <= n;
    for (size_t k = 1; ok && k < len; ++k) {
      const unsigned char b = p[i + k];
      ok = k == 1 ? (b >= lo && b <= hi) : (b >= 0x80 && b <= 0xBF);
    }
    if (ok) {
      out.append(in.substr(i, len));
      i += len;
    } else {
      out += "\xEF\xBF\xBD";
      ++i;
    }
  }
  return out;
}

bool is_terminal_state(const std::string& state) {
  return state == "completed" || state == "canceled" || state == "aborted";
}

Ledger::Ledger(const std::filesystem::path& file) : file_(file) {
  if (file.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(file.parent_path(), ec);
  }
  writer_ = std::make_unique<Connection>(file, false);
  schema_version_ = migrate(*writer_, builtin_migrations());
}

Ledger::~Ledger() = default;

template <class F>
auto Ledger::write(F&& f) -> decltype(f()) {
  std::lock_guard lock(write_mu_);
  auto note = [this](const std::string& error) {
    std::lock_guard h(health_mu_);
    write_error_ = error;
  };
  // A failed write may still have committed part of its work (COMMIT is the last
  // step, but a caller's f may run several transactions): move the generation
  // either way, a spurious move costs readers one fresh read.
  struct Bump {
    std::atomic<uint64_t>& g;
    ~Bump() { g.fetch_add(1, std::memory_order_release); }
  } bump{generation_};
  try {
    if constexpr (std::is_void_v<decltype(f())>) {
      f();
      note("");
    } else {
      auto r = f();
      note("");
      return r;
    }
  } catch (const LedgerError& e) {
    if (e.storage_failure()) note(e.what());
    throw;
  }
}

std::string Ledger::create_checkout(const std::string& lane, const json& request,
                                    const std::string& currency,
                                    const std::optional<std::string>& idempotency_key,
                                    const std::string& request_hash, const std::string& principal) {
  return write([&] {
    Transaction tx(*writer_);
    const std::string at = now_iso();
    const std::string id = new_checkout_id(at);
    writer_->prepare("INSERT INTO checkouts (id, lane, created_at, currency, request_json, started_by) "
                     "VALUES (?,?,?,?,?,?)")
        .bind(1, std::string_view(id)).bind(2, std::string_view(lane)).bind(3, std::string_view(at))
        .bind(4, std::string_view(currency)).bind(5, std::string_view(storable(request).dump()))
        .bind(6, std::string_view(principal)).run();
    if (idempotency_key) {
      writer_->prepare("INSERT INTO idempotency_keys (principal, key, request_hash, checkout_id, created_at) "
                       "VALUES (?,?,?,?,?)")
          .bind(1, std::string_view(principal)).bind(2, std::string_view(*idempotency_key))
          .bind(3, std::string_view(request_hash)).bind(4, std::string_view(id)).bind(5, std::string_view(at)).run();
    }
    json accepted{{"state", "accepted"}};
    if (!principal.empty()) accepted["by"] = principal;
    insert_event(id, "checkout.state", accepted);
    tx.commit();
    return id;
  });
}

// Caller holds write_mu_ inside a transaction.
Event Ledger::insert_event(const std::string& checkout_id, const std::string& type, const json& payload) {
  auto q = writer_->prepare("SELECT lane, (SELECT coalesce(max(seq), 0) FROM events WHERE checkout_id = ?1) "
                            "FROM checkouts WHERE id = ?1");
  q.bind(1, std::string_view(checkout_id));
  if (!q.step()) throw LedgerError("unknown checkout '" + checkout_id + "'");
  Event e;
  e.checkout_id = checkout_id;
  e.lane = q.text(0);
  e.seq = q.int64(1) + 1;
  e.at = now_iso();
  e.type = valid_utf8(type);
  e.payload = storable(payload);
  writer_->prepare("INSERT INTO events (checkout_id, seq, at, type, payload) VALUES (?,?,?,?,?)")
      .bind(1, std::string_view(checkout_id)).bind(2, e.seq).bind(3, std::string_view(e.at))
      .bind(4, std::string_view(e.type)).bind(5, std::string_view(e.payload.dump())).run();
  e.gseq = writer_->last_insert_rowid();
  return e;
}

Event Ledger::append_event(const std::string& checkout_id, const std::string& type, const json& payload) {
  return write([&] {
    Transaction tx(*writer_);
    Event e = insert_event(checkout_id, type, payload);
    tx.commit();
    return e;
  });
}

Event Ledger::append_line_item(const std::string& checkout_id, const LineItemInput& item) {
  if (!is_gtin14_text(item.gtin14))
    throw LedgerError("line item: gtin14 must be 14 digits, got '" + item.gtin14 + "'");
  return write([&] {
  Transaction tx(*writer_);
  auto q = writer_->prepare("SELECT coalesce(max(line_no), 0) + 1 FROM line_items WHERE checkout_id = ?");
  q.bind(1, std::string_view(checkout_id));
  q.step();
  const int64_t line_no = q.int64(0);
  json payload = item.details;
  payload["line_no"] = line_no;
  payload["gtin14"] = item.gtin14;
  const std::string symbology = valid_utf8(item.symbology), raw_text = valid_utf8(item.raw_text);
  const std::optional<std::string> name = valid_utf8_opt(item.name);
  payload["symbology"] = symbology;
  payload["raw_text"] = raw_text;
  payload["name"] = name ? json(*name) : json(nullptr);
  payload["price_cents"] = item.price_cents ? json(*item.price_cents) : json(nullptr);
  if (item.voids_line) payload["voids_line"] = *item.voids_line;
  Event e = insert_event(checkout_id, item.voids_line ? "item.voided" : "item.added", payload);
  writer_->prepare("INSERT INTO line_items (checkout_id, line_no, event_seq, gtin14, symbology, raw_text, "
                   "name, price_cents, voids_line, at) VALUES (?,?,?,?,?,?,?,?,?,?)")
      .bind(1, std::string_view(checkout_id)).bind(2, line_no).bind(3, e.seq)
      .bind(4, std::string_view(item.gtin14)).bind(5, std::string_view(symbology))
      .bind(6, std::string_view(raw_text)).bind(7, name).bind(8, item.price_cents)
      .bind(9, item.voids_line).bind(10, std::string_view(e.at)).run();
  tx.commit();
  return e;
  });
}

Event Ledger::append_failure(const std::string& checkout_id, const std::string& kind,
                             const std::string& message, bool needs_attention, const json& details) {
  return write([&] {
  Transaction tx(*writer_);
  json payload = details;
  const std::string k = valid_utf8(kind), m = valid_utf8(message);
  payload["kind"] = k;
  payload["message"] = m;
  payload["needs_attention"] = needs_attention;
  Event e = insert_event(checkout_id, "failure.recorded", payload);
  writer_->prepare("INSERT INTO failures (checkout_id, event_seq, kind, message, needs_attention, at) "
                   "VALUES (?,?,?,?,?,?)")
      .bind(1, std::string_view(checkout_id)).bind(2, e.seq).bind(3, std::string_view(k))
      .bind(4, std::string_view(m)).bind(5, int64_t{needs_attention ? 1 : 0})
      .bind(6, std::string_view(e.at)).run();
  tx.commit();
  return e;
  });
}

void Ledger::upsert_product(const Product& p) {
  if (!is_gtin14_text(p.gtin14)) throw LedgerError("product: gtin14 must be 14 digits, got '" + p.gtin14 + "'");
  write([&] {
    Statement s = writer_->prepare(kUpsertProduct);
    bind_product(s, p).run();
  });
}

int Ledger::seed_catalogue(const std::filesystem::path& file, const std::string& default_currency) {
  std::ifstream in(file);
  if (!in) throw LedgerError("catalogue " + file.string() + ": cannot read");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw LedgerError("catalogue " + file.string() + ": not JSON: " + e.what());
  }
  const json& list = j.is_object() && j.contains("items") ? j["items"] : j;
  if (!list.is_array()) throw LedgerError("catalogue " + file.string() + ": expected an array or {\"items\": [...]}");
  std::vector<Product> products;
  for (size_t i = 0; i < list.size(); ++i) {
    const json& e = list[i];
    const std::string where = "catalogue " + file.string() + ": entry " + std::to_string(i) + ": ";
    try {
      Product p;
      std::string g = e.contains("gtin14") ? e.at("gtin14").get<std::string>() : e.at("gtin").get<std::string>();
      if (g.size() < 14) g.insert(0, 14 - g.size(), '0');
      p.gtin14 = g;
      // A display name reads better on a receipt than a short key, when both exist.
      p.name = e.contains("display_name") ? e.at("display_name").get<std::string>() : e.at("name").get<std::string>();
      p.price_cents = e.at("price_cents").get<int64_t>();
      p.currency = e.value("currency", default_currency);
      if (e.contains("pack_mm")) p.pack_mm = pack_of(e.at("pack_mm"));
      if (!is_gtin14_text(p.gtin14)) throw LedgerError("gtin '" + g + "' is not 8-14 digits");
      products.push_back(std::move(p));
    } catch (const std::exception& ex) {
      throw LedgerError(where + ex.what());
    }
  }
  write([&] {
    Transaction tx(*writer_);
    for (const auto& p : products) {
      Statement s = writer_->prepare(kUpsertProduct);
      bind_product(s, p).run();
    }
    tx.commit();
  });
  return static_cast<int>(products.size());
}

}  // namespace checkout::ledger
