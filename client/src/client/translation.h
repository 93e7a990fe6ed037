#pragma once
// The client's wire adapter: ClientPlanRequest → fg::idl::PlanRequest, fg::idl::PlanReply →
// ClientPlanReply, fg::idl::ServiceStatus → ServiceInfo. With planning_client.cc and the CLI's
// in-process path (cli_local.cc) the only client code that sees generated types.

#include <string>

#include "fg/client/planning_client.h"
#include "fg/idl/fluentgrasp.h"

namespace fg::client {

/// The wire request. Copies what the caller gave, checks nothing (the service does).
void TranslateRequest(const ClientPlanRequest& request, const std::string& request_id,
                      const std::string& client_id, const std::string& service_id, bool progress,
                      idl::PlanRequest* wire);

/// The reply; a reply whose matrices do not fit their shapes becomes kProtocolError.
ClientPlanReply TranslateReply(const idl::PlanReply& wire);

ServiceInfo TranslateStatus(const idl::ServiceStatus& wire);

ReplyStatus FromWire(idl::StatusCode code, bool* known);

}  // namespace fg::client
