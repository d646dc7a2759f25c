// touchaffect: recognise affect from touch, and explore why it succeeds or fails.
// Exit codes: 0 success, 1 runtime error (message on stderr), 2 usage error.
#include <algorithm>
#include <iostream>

#include "app/cli/command.hpp"
#include "core/error.hpp"
#include "core/isa.hpp"

int main(int argc, char** argv) {
  using namespace ta::app;
  CLI::App cli{"TouchAffect: affect recognition from touch of a robot pet (Altun & MacLean 2015)",
               "touchaffect"};
  cli.set_version_flag("--version", [] {
    return std::string("touchaffect ") + TOUCHAFFECT_VERSION +
           " (kernels: " + ta::isaName(ta::isaLevel()) + ", CPU supports " +
           ta::isaName(ta::isaSupported()) +
           "; cap with TOUCHAFFECT_ISA=portable|avx2|avx512|avx512vbmi2)";
  });
  cli.require_subcommand(0, 1);

  auto specs = commandRegistry();
  std::stable_sort(specs.begin(), specs.end(),
                   [](const CommandSpec& a, const CommandSpec& b) { return a.order < b.order; });
  for (const CommandSpec& spec : specs)
    spec.configure(*cli.add_subcommand(spec.name, spec.summary));

  try {
    ta::checkIsaCap();
    cli.parse(argc, argv);
    // No command: the GUI when there is a display (its errors are reported like a command's).
    if (cli.get_subcommands().empty()) {
      if (defaultAction()) return defaultAction()();
      std::cout << cli.help();
    }
  } catch (const CLI::CallForHelp& e) {
    return cli.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return cli.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return cli.exit(e);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return cli.exit(e);
    cli.exit(e);
    return 2;
  } catch (const ta::InputError& e) {
    std::cerr << "touchaffect: error: " << e.what() << "\n";
    return 1;
  } catch (const ta::Cancelled&) {
    std::cerr << "touchaffect: cancelled\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "touchaffect: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
