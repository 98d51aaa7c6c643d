// A process's set of DDS endpoints, declared as a list of the topic types it
// reads and writes and created in one call: one Topic per type (shared by its
// reader and writer), one Reader per read type, one Writer per written type.
//
//   using NodeEndpoints =
//       dds::Endpoints<dds::Reads<cartomatic_msgs_SimClock, cartomatic_msgs_LaserScan>,
//                      dds::Writes<cartomatic_msgs_TrackCommand>>;
//   Result<std::unique_ptr<NodeEndpoints>> e = NodeEndpoints::Create(participant, {&bytes});
//   (*e)->reader<cartomatic_msgs_LaserScan>();   // Typed; a type not declared does not compile.
//
// Ownership: the Endpoints own their topics, readers and writers; the
// Participant and the BytesCounter are borrowed and must outlive them (declare
// the Endpoints after the Participant). Heap-allocated and not movable, because
// a DdsLoop keeps pointers to the readers.
// Threading: as entities.h (writers from any thread, readers taken on one).
#ifndef CARTOMATIC_SHARED_DDS_ENDPOINTS_H_
#define CARTOMATIC_SHARED_DDS_ENDPOINTS_H_

#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <type_traits>

#include "shared/core/status.h"
#include "shared/dds/counters.h"
#include "shared/dds/entities.h"
#include "shared/dds/participant.h"
#include "shared/dds/qos.h"
#include "shared/dds/topic_names.h"

namespace cartomatic::dds {

// The topic types a process reads and writes (generated C structs of shared/msgs).
template <typename... T>
struct Reads {};
template <typename... T>
struct Writes {};

// Every field has a default so designated initializers may skip any.
struct EndpointOptions {
  BytesCounter* bytes = nullptr;  // Counts what every writer sends; borrowed, may be null.
  QosOptions qos = {};            // For every topic, reader and writer (the profiles' knobs).
  // Issue 17 §1: the robot whose per-robot topics (topic_names.h: the sensor
  // topics) these endpoints use. Required when a per-robot type is declared.
  std::optional<int> robot = std::nullopt;
};

namespace endpoints_internal {

template <typename T, typename... Ts>
inline constexpr bool kContains = (std::is_same_v<T, Ts> || ...);

template <typename... Ts>
struct TypeSet {};

// The types of Rest appended to Out, each once, in first-seen order.
template <typename Out, typename... Rest>
struct Dedup;
template <typename... Out>
struct Dedup<TypeSet<Out...>> {
  using type = TypeSet<Out...>;
};
template <typename... Out, typename T, typename... Rest>
struct Dedup<TypeSet<Out...>, T, Rest...> {
  using type = typename std::conditional_t<kContains<T, Out...>, Dedup<TypeSet<Out...>, Rest...>,
                                           Dedup<TypeSet<Out..., T>, Rest...>>::type;
};

template <typename Set>
struct TopicSlots;
template <typename... Ts>
struct TopicSlots<TypeSet<Ts...>> {
  using type = std::tuple<std::optional<Topic<Ts>>...>;
};

template <typename... Ts>
inline constexpr bool kDistinct =
    std::is_same_v<typename Dedup<TypeSet<>, Ts...>::type, TypeSet<Ts...>>;

}  // namespace endpoints_internal

template <typename ReadList, typename WriteList>
class Endpoints;

template <typename... R, typename... W>
class Endpoints<Reads<R...>, Writes<W...>> {
  static_assert(endpoints_internal::kDistinct<R...>, "a topic type is read twice");
  static_assert(endpoints_internal::kDistinct<W...>, "a topic type is written twice");

 public:
  // Creates every topic, then the readers, then the writers. Fails with the
  // first Cyclone error, naming the call and the topic.
  static Result<std::unique_ptr<Endpoints>> Create(const Participant& participant,
                                                   const EndpointOptions& options = {}) {
    std::unique_ptr<Endpoints> e(new Endpoints());
    Status s = e->CreateTopics(UniqueTypes{}, participant, options);
    // Each fold stops at the first failure (&& short-circuits).
    (void)(s.ok() &&
           ((s = Emplace(std::get<std::optional<Reader<R>>>(e->readers_),
                         Reader<R>::Create(participant, e->template topic<R>(), options.qos)))
                .ok() &&
            ...));
    (void)(s.ok() && ((s = Emplace(std::get<std::optional<Writer<W>>>(e->writers_),
                                   Writer<W>::Create(participant, e->template topic<W>(),
                                                     options.qos, options.bytes)))
                          .ok() &&
                      ...));
    if (!s.ok()) return s;
    return e;
  }

  Endpoints(const Endpoints&) = delete;
  Endpoints& operator=(const Endpoints&) = delete;

  template <typename T>
  Reader<T>& reader() {
    static_assert(endpoints_internal::kContains<T, R...>, "not a read topic of these endpoints");
    return *std::get<std::optional<Reader<T>>>(readers_);
  }
  template <typename T>
  Writer<T>& writer() {
    static_assert(endpoints_internal::kContains<T, W...>, "not a written topic of these endpoints");
    return *std::get<std::optional<Writer<T>>>(writers_);
  }
  template <typename T>
  const Topic<T>& topic() const {
    static_assert(endpoints_internal::kContains<T, R..., W...>, "not a topic of these endpoints");
    return *std::get<std::optional<Topic<T>>>(topics_);
  }

 private:
  using UniqueTypes =
      typename endpoints_internal::Dedup<endpoints_internal::TypeSet<>, R..., W...>::type;

  Endpoints() = default;

  template <typename... T>
  Status CreateTopics(endpoints_internal::TypeSet<T...>, const Participant& participant,
                      const EndpointOptions& options) {
    Status s;
    (void)((s = CreateTopic<T>(participant, options)).ok() && ...);
    return s;
  }

  template <typename T>
  Status CreateTopic(const Participant& participant, const EndpointOptions& options) {
    if (kPerRobotTopic<T> && !options.robot) {
      return InvalidArgumentError("topic " + std::string(TopicTraits<T>::kName) +
                                  " is one topic per robot: EndpointOptions.robot must be set");
    }
    return Emplace(std::get<std::optional<Topic<T>>>(topics_),
                   Topic<T>::Create(participant, options.qos, options.robot));
  }

  template <typename E>
  static Status Emplace(std::optional<E>& slot, Result<E> made) {
    if (!made.ok()) return made.status();
    slot.emplace(std::move(made).value());
    return Status::Ok();
  }

  // Declaration order = destruction in reverse: readers and writers before their topics.
  typename endpoints_internal::TopicSlots<UniqueTypes>::type topics_;
  std::tuple<std::optional<Reader<R>>...> readers_;
  std::tuple<std::optional<Writer<W>>...> writers_;
};

}  // namespace cartomatic::dds

#endif  // CARTOMATIC_SHARED_DDS_ENDPOINTS_H_
