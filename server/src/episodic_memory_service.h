#pragma once

#include "authorizer.h"
#include "ella/engine/engine.h"
#include "ella/memory/v1/episodic_memory.grpc.pb.h"

namespace ella::server {

/// ella.memory.v1.EpisodicMemory: translates and delegates to engine::EpisodicStore.
class EpisodicMemoryService final : public ella::memory::v1::EpisodicMemory::CallbackService {
 public:
  EpisodicMemoryService(engine::Engine* engine, const Authorizer* auth)
      : engine_(engine), auth_(auth) {}

  grpc::ServerUnaryReactor* AddEvents(grpc::CallbackServerContext* context,
                                      const ella::memory::v1::AddEventsRequest* request,
                                      ella::memory::v1::AddEventsResponse* response) override;
  grpc::ServerUnaryReactor* GetEvent(grpc::CallbackServerContext* context,
                                     const ella::memory::v1::GetEventRequest* request,
                                     ella::memory::v1::Event* response) override;
  grpc::ServerWriteReactor<ella::memory::v1::Event>* ListEvents(
      grpc::CallbackServerContext* context,
      const ella::memory::v1::ListEventsRequest* request) override;
  grpc::ServerUnaryReactor* DeleteEvents(grpc::CallbackServerContext* context,
                                         const ella::memory::v1::DeleteEventsRequest* request,
                                         ella::memory::v1::DeleteEventsResponse* response) override;
  grpc::ServerUnaryReactor* Retrieve(grpc::CallbackServerContext* context,
                                     const ella::memory::v1::RetrieveRequest* request,
                                     ella::memory::v1::RetrieveResponse* response) override;

 private:
  engine::Engine* engine_;
  const Authorizer* auth_;
};

}  // namespace ella::server
