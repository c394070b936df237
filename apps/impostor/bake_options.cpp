#include "bake_options.h"

#include "libbake/bake_options.h"
#include "libbake/error.h"
#include "libbake/frames.h"

namespace impostor {

void addSettingOptions(CLI::App& cmd, BakeOptions& o) {
    for (const libbake::BakeOption& row : libbake::bakeOptions()) {
        const std::string flag = libbake::optionFlag(row);
        const std::string help = libbake::optionHelp(row);
        if (row.kind == libbake::OptionKind::Flag) {
            o.registered[row.name] = cmd.add_flag(flag, o.flags[row.name], help);
            continue;
        }
        // CLI11's help: "--max-layers INT=8", "--axis TEXT:{auto,x,y,z}=auto" (a choice checked by CLI11 too).
        const bool whole = row.kind == libbake::OptionKind::Int, real = row.kind == libbake::OptionKind::Real;
        CLI::Option* opt = cmd.add_option(flag, o.text[row.name], help)->type_name(whole ? "INT" : real ? "FLOAT" : "TEXT");
        if (row.kind == libbake::OptionKind::Choice) opt->check(CLI::IsMember(row.choices));
        const std::string shown = libbake::optionDefault(row);
        if (!shown.empty()) opt->default_str(shown);
        o.registered[row.name] = opt;
    }
}

bool BakeOptions::given(const std::string& name) const {
    auto it = registered.find(name);
    return it != registered.end() && it->second->count() > 0;
}

void BakeOptions::resolve() {
    job_ = libbake::BakeJob{};
    std::set<std::string> names;
    for (const libbake::BakeOption& row : libbake::bakeOptions()) {
        if (!given(row.name)) continue;
        names.insert(row.name);
        libbake::setBakeOption(job_, row, row.kind == libbake::OptionKind::Flag ? std::string() : text[row.name]);
    }
    libbake::noteFixed(job_, names);
    libbake::checkBakeJob(job_, names);
}

std::set<std::string> BakeOptions::givenNames() const {
    std::set<std::string> names;
    for (const auto& [name, option] : registered)
        if (option->count() > 0) names.insert(name);
    return names;
}

}  // namespace impostor
