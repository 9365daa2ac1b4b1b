#include "services/identity/identity.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include <unistd.h>

namespace naostack::identity {

const runtime::ParamTable<Params>& params_table()
{
  using runtime::in;
  static const auto t =
      runtime::ParamTable<Params>()
          .number("team_number", &Params::team_number, in(0, 255), "",
                  "SPL team number; 0: not assigned (set per robot by naostack deploy)")
          .number("player_number", &Params::player_number, in(0, kMaxPlayer), "",
                  "player number 1..20; 0: not assigned (set per robot by naostack deploy)")
          .flag("goalkeeper", &Params::goalkeeper, "this robot is the goalkeeper")
          .text("kept_file", &Params::kept_file, {},
                "file a number given at run time (naostack replace) is kept in across restarts; empty: not kept")
          .rule("goalkeeper", [](const Params& p) { return check(p.identity()); });
  return t;
}

std::string check(const Identity& id)
{
  if (id.team_number < 0 || id.team_number > 255)
    return "team_number " + std::to_string(id.team_number) + " is not 0..255";
  if (id.player_number < 0 || id.player_number > kMaxPlayer)
    return "player_number " + std::to_string(id.player_number) + " is not 0..20";
  if (id.goalkeeper && id.player_number == 0) return "goalkeeper without a player number";
  if (id.player_number != 0 && id.team_number == 0)
    return "player_number " + std::to_string(id.player_number) + " without a team_number";
  return "";
}

std::string describe(const Identity& id)
{
  std::string s = id.team_number == 0 ? std::string("no team") : "team " + std::to_string(id.team_number);
  s += id.player_number == 0 ? std::string(", no player number") : ", player " + std::to_string(id.player_number);
  if (id.goalkeeper) s += " (goalkeeper)";
  return s;
}

std::optional<Identity> load_kept(const std::filesystem::path& file, std::string& error)
{
  error.clear();
  std::error_code ec;
  if (file.empty() || !std::filesystem::exists(file, ec)) return std::nullopt;
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) {
    error = file.string() + ": cannot be read";
    return std::nullopt;
  }
  try {
    const auto p = runtime::Params::from_string(text.str(), file.string());
    Identity id;
    id.team_number = p.get<int>("team_number");
    id.player_number = p.get<int>("player_number");
    id.goalkeeper = p.get<bool>("goalkeeper");
    if (const std::string why = check(id); !why.empty()) {
      error = file.string() + ": " + why;
      return std::nullopt;
    }
    return id;
  } catch (const std::exception& e) {
    error = e.what();
    return std::nullopt;
  }
}

void save_kept(const std::filesystem::path& file, const Identity& id, const std::string& source)
{
  if (const std::string why = check(id); !why.empty())
    throw std::runtime_error(file.string() + ": refusing to keep an invalid identity: " + why);
  std::error_code ec;
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path(), ec);
  const std::filesystem::path tmp = file.string() + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << "# Kept by the identity node: a number given at run time (" << source << ").\n"
        << "# `naostack deploy` removes this file; delete it to return to the deployed number.\n"
        << "team_number: " << id.team_number << "\nplayer_number: " << id.player_number
        << "\ngoalkeeper: " << (id.goalkeeper ? "true" : "false") << "\n";
    out.flush();
    if (!out) {
      std::filesystem::remove(tmp, ec);
      throw std::runtime_error(tmp.string() + ": write failed");
    }
  }
  std::filesystem::rename(tmp, file, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(file.string() + ": rename failed: " + ec.message());
  }
}

}  // namespace naostack::identity
