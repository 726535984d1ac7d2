#pragma once
/// The real-time jobs (docs/deploy.md, "Hardware in the loop"): the plant
/// of a gain file's conditions in real time (deploy/hil_plant.h), exchanging
/// state and torque with a controller process over UDP on loopback, and the
/// report of how the loop kept its deadlines and tracked beside the offline
/// simulation. plant-server waits for a controller of the user's own; hil
/// builds the exported controller (examples/hil/) with cc and runs it.

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/fields.h"
#include "app/hooks.h"
#include "app/scenario_io.h"

#ifndef ASMC_HIL_CLIENT_SOURCE
#define ASMC_HIL_CLIENT_SOURCE "examples/hil/asmc_hil_client.c"
#endif

namespace asmc::app {

struct PlantServerOptions {
  ScenarioRequest request;  ///< --gains (required): its conditions set the plant
  double port = 47000;      ///< UDP port on 127.0.0.1 (0: any free port)
  double rate = 1000.0, duration = 10.0, wait = 30.0;
  std::vector<OptionRow> Rows() {
    std::vector<OptionRow> rows = ScenarioRows(request, true);
    rows.push_back({"--port", "UDP port on 127.0.0.1 (0: any free port)", &port, Whole(0, 65535)});
    rows.push_back({"--rate", "control rate [Hz]", &rate, Number(10.0, 20000.0)});
    rows.push_back({"--duration", "wall-clock seconds of the session", &duration, Number(0.0, 3600.0, true)});
    rows.push_back({"--wait", "seconds to wait for the controller's hello", &wait, Number(0.0, 3600.0, true)});
    for (OptionRow& r : FaultRows(request)) rows.push_back(std::move(r));
    return rows;
  }
  Problem Validate() const {
    PlantServerOptions copy = *this;
    return ValidateRows(copy.Rows());
  }
};

struct HilOptions {
  ScenarioRequest request;  ///< --gains (required): the gain set run in the loop
  double rate = 1000.0, duration = 10.0;
  std::string client_source = ASMC_HIL_CLIENT_SOURCE;
  std::string real = "double";  ///< the client's ASMC_REAL: double or float
  std::vector<OptionRow> Rows() {
    std::vector<OptionRow> rows = ScenarioRows(request, true);
    rows.push_back({"--rate", "control rate [Hz]", &rate, Number(10.0, 20000.0)});
    rows.push_back({"--duration", "wall-clock seconds of the session", &duration, Number(0.0, 3600.0, true)});
    rows.push_back(
        {"--client-source", "the controller process's C source (built with cc)", &client_source, Path()});
    rows.push_back({"--real", "the client's arithmetic: double or float (-DASMC_REAL=float)", &real,
                    Choice({"double", "float"})});
    for (OptionRow& r : FaultRows(request)) rows.push_back(std::move(r));
    return rows;
  }
  Problem Validate() const {
    HilOptions copy = *this;
    return ValidateRows(copy.Rows());
  }
};

struct HilSummary {
  nlohmann::json document;  ///< the report (format asmc-hil/1)
  long held = 0, steps = 0;
  std::string Markdown() const;
};

/// Binds the port, tells `listening` which one, waits for a controller's
/// hello and runs the session. Hooks' stop ends it early: Stopped.
HilSummary PlantServerJob(const PlantServerOptions& options, const Hooks& hooks,
                          const std::function<void(int port)>& listening = {});
/// Exports the gain set into a scratch folder, builds the client with cc,
/// runs it against the plant and reports; the scratch folder goes with it.
HilSummary HilJob(const HilOptions& options, const Hooks& hooks = {});

}  // namespace asmc::app
