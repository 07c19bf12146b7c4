#include "episodic_memory_service.h"

#include <chrono>

#include "absl/strings/str_cat.h"
#include "ella/base/status_macros.h"
#include "ella/server/proto_convert.h"
#include "reactor_util.h"

namespace ella::server {
namespace {

/// Events fetched from the engine per page of a ListEvents stream: bounds the memory one stream
/// holds while keeping RocksDB reads batched.
constexpr size_t kListPageEvents = 256;

/// Streams one ListEvents call page by page; deletes itself when gRPC is done with it.
class ListEventsReactor final : public grpc::ServerWriteReactor<v1::Event> {
 public:
  /// Finishes at once with `access` when that is not OK (the caller may not read the agent).
  ListEventsReactor(engine::EpisodicStore* store, const v1::ListEventsRequest& request,
                    const absl::Status& access)
      : store_(store), agent_id_(request.agent_id()), remaining_(request.limit()) {
    if (!access.ok()) {
      Finish(ToGrpcStatus(access));
      return;
    }
    absl::StatusOr<engine::TimeRange> range = FromProto(request);
    if (!range.ok()) {
      Finish(ToGrpcStatus(range.status()));
      return;
    }
    range_ = *range;
    unlimited_ = request.limit() == 0;
    WriteNext();
  }

  void OnWriteDone(bool ok) override {
    if (!ok) {  // client gone or call cancelled
      Finish(grpc::Status(grpc::StatusCode::CANCELLED, "stream cancelled"));
      return;
    }
    WriteNext();
  }

  void OnDone() override { delete this; }

 private:
  void WriteNext() {
    if (next_ == page_.events.size()) {
      if (fetched_once_ && !page_.resume_after) {
        Finish(grpc::Status::OK);
        return;
      }
      const size_t want =
          unlimited_ ? kListPageEvents : std::min<size_t>(kListPageEvents, remaining_);
      if (want == 0) {
        Finish(grpc::Status::OK);
        return;
      }
      const uint64_t after = page_.resume_after.value_or(0);
      absl::StatusOr<engine::EpisodicStore::ListPage> page =
          store_->ListEvents(agent_id_, range_, after, want);
      if (!page.ok()) {
        Finish(ToGrpcStatus(page.status()));
        return;
      }
      page_ = *std::move(page);
      next_ = 0;
      fetched_once_ = true;
      if (page_.events.empty()) {
        Finish(grpc::Status::OK);
        return;
      }
    }
    current_.Clear();
    ToProto(page_.events[next_++], current_);
    if (!unlimited_) --remaining_;
    StartWrite(&current_);
  }

  engine::EpisodicStore* store_;
  std::string agent_id_;
  engine::TimeRange range_;
  bool unlimited_ = true;
  size_t remaining_;
  engine::EpisodicStore::ListPage page_;
  size_t next_ = 0;
  bool fetched_once_ = false;
  v1::Event current_;
};

}  // namespace

grpc::ServerUnaryReactor* EpisodicMemoryService::AddEvents(grpc::CallbackServerContext* context,
                                                           const v1::AddEventsRequest* request,
                                                           v1::AddEventsResponse* response) {
  return HandleAgentCall(
      context, auth_, "AddEvents", request->agent_id(), true, [&]() -> absl::Status {
        std::vector<engine::Event> events;
        events.reserve(static_cast<size_t>(request->events_size()));
        for (int i = 0; i < request->events_size(); ++i) {
          ASSIGN_OR_RETURN(engine::Event event,
                           FromProto(request->events(i), absl::StrCat("events[", i, "]")));
          events.push_back(std::move(event));
        }
        ASSIGN_OR_RETURN(std::vector<uint64_t> ids,
                         engine_->episodic().AddEvents(request->agent_id(), std::move(events)));
        response->mutable_event_ids()->Add(ids.begin(), ids.end());
        return absl::OkStatus();
      });
}

grpc::ServerUnaryReactor* EpisodicMemoryService::GetEvent(grpc::CallbackServerContext* context,
                                                          const v1::GetEventRequest* request,
                                                          v1::Event* response) {
  return HandleAgentCall(
      context, auth_, "GetEvent", request->agent_id(), false, [&]() -> absl::Status {
        ASSIGN_OR_RETURN(engine::Event event,
                         engine_->episodic().GetEvent(request->agent_id(), request->event_id()));
        ToProto(event, *response);
        return absl::OkStatus();
      });
}

grpc::ServerWriteReactor<v1::Event>* EpisodicMemoryService::ListEvents(
    grpc::CallbackServerContext* context, const v1::ListEventsRequest* request) {
  return new ListEventsReactor(&engine_->episodic(), *request,
                               auth_->CheckAgent(*context, request->agent_id(), false));
}

grpc::ServerUnaryReactor* EpisodicMemoryService::DeleteEvents(
    grpc::CallbackServerContext* context, const v1::DeleteEventsRequest* request,
    v1::DeleteEventsResponse* response) {
  return HandleAgentCall(
      context, auth_, "DeleteEvents", request->agent_id(), true, [&]() -> absl::Status {
        const std::vector<uint64_t> ids(request->event_ids().begin(), request->event_ids().end());
        ASSIGN_OR_RETURN(uint64_t deleted,
                         engine_->episodic().DeleteEvents(request->agent_id(), ids));
        response->set_deleted(deleted);
        return absl::OkStatus();
      });
}

grpc::ServerUnaryReactor* EpisodicMemoryService::Retrieve(grpc::CallbackServerContext* context,
                                                          const v1::RetrieveRequest* request,
                                                          v1::RetrieveResponse* response) {
  // A retrieval that records last-access times writes.
  return HandleAgentCall(context, auth_, "Retrieve", request->agent_id(), !request->read_only(),
                         [&]() -> absl::Status {
                           ASSIGN_OR_RETURN(engine::RetrievalQuery query, FromProto(*request));
                           // A caller that went away, or whose deadline passed, stops the search
                           // between chunks.
                           query.interrupted = InterruptionOf(context);
                           ASSIGN_OR_RETURN(
                               engine::RetrievalResult result,
                               engine_->episodic().Retrieve(request->agent_id(), query));
                           ToProto(result, *response);
                           return absl::OkStatus();
                         });
}

}  // namespace ella::server
