#pragma once
/// asmc's jobs, one per command, as a library (asmc::app): each an Options
/// struct whose fields are declared once as rows (app/fields.h: the flags,
/// the Python keywords and Validate come from them), a function
/// `XJob(const XOptions&, const Hooks&) -> XSummary`, and a Summary that
/// gives its own documents (JSON, markdown) and the text the command line
/// prints. Hooks (app/hooks.h) carry progress, lines, the stop request and
/// the ensemble runner. A front end adds only its files, figures and
/// printing: cli/ for the command line, python/ for the Python package.
///
///   simulate        app/simulate.h        SimulateJob
///   reproduce       app/reproduce.h       ReproduceJob
///   export          app/export.h          ExportJob
///   plant-server    app/hil.h             PlantServerJob
///   hil             app/hil.h             HilJob
///   pil             app/pil.h             PilJob
///   excite          app/excite.h          ExciteJob
///   identify        app/identify.h        IdentifyJob (in the identify module, app/identify_module.h)
///   tune            app/tune.h            TuneJob
///   validate        app/validate.h        ValidateJob
///   stress          app/stress.h          StressJob
///   adaptation-map  app/adaptation_map.h  AdaptationMapJob

#include "app/excite.h"
#include "app/export.h"
#include "app/hil.h"
#include "app/hooks.h"
#include "app/identify.h"
#include "app/pil.h"
#include "app/reproduce.h"
#include "app/simulate.h"
#ifdef ASMC_WITH_TUNING
#include "app/adaptation_map.h"
#include "app/stress.h"
#include "app/tune.h"
#include "app/validate.h"
#endif
